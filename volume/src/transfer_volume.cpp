#include <prtlight/volume/transfer_volume.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>

#include "core/internal/parallel_for.hpp"

namespace prtlight {

void checkTransferVolume(const TransferVolume& t) {
  checkGrid(t.grid);
  if (t.skyOrder < 1 || t.skyOrder > kMaxOrder)
    throw Error("transfer volume: sky order " + std::to_string(t.skyOrder) + " is not within 1.." +
                std::to_string(kMaxOrder));
  const std::size_t probes = t.grid.probeCount(), rows = t.rowsPerProbe();
  if (t.constant.size() != probes * rows || t.transfer.size() != probes * t.skyCoeffs() * rows ||
      t.valid.size() != probes || (!t.depth.empty() && t.depth.size() != probes * 12))
    throw Error("transfer volume: its arrays do not match its grid");
  auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float f) { return std::isfinite(f); });
  };
  if (!finite(t.constant) || !finite(t.transfer) || !finite(t.depth))
    throw Error("transfer volume: it holds a non-finite value");
}

namespace {

// Probes per task: enough work (~100 us at order 3) to hide the scheduler, few enough to share
// a 384-probe grid between two threads.
constexpr std::size_t kProbesPerTask = 32;
// A probe's rows up to order 8 with gradients (TransferVolume::rowsPerProbe) fit on the stack.
constexpr std::size_t kStackRows = 8 * 8 * 12;

} // namespace

void relight(const TransferVolume& t, const ShRgb& skyIn, RadianceVolume& out) {
  if (t.grid.probeCount() * t.rowsPerProbe() != t.constant.size() ||
      t.transfer.size() != t.constant.size() * t.skyCoeffs())
    throw Error("relight: the transfer volume's arrays do not match its grid");
  if (skyIn.order < 0 || skyIn.coeffs.size() != std::size_t(skyIn.order) * skyIn.order)
    throw Error("relight: malformed sky SH");
  const ShRgb sky = withOrder(toConvention(skyIn, ShConvention::CondonShortley), t.skyOrder);
  for (const glm::dvec3& c : sky.coeffs)
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
      throw Error("relight: the sky SH holds a non-finite value");
  const std::size_t probes = t.grid.probeCount(), rows = t.rowsPerProbe(), skyN = t.skyCoeffs();
  const std::size_t radianceRows = std::size_t(t.grid.order) * t.grid.order * 3;
  const bool sameShape = out.grid.dims == t.grid.dims && out.grid.order == t.grid.order &&
                         out.coeffs.size() == probes * radianceRows &&
                         out.gradients.size() == (t.hasGradients ? 3 * probes * radianceRows : 0);
  if (!sameShape) out = RadianceVolume(t.grid, t.hasGradients);
  out.grid = t.grid;
  out.bake = t.bake;
  out.valid = t.valid;
  // The depth moments (12 floats a probe, 1.5 MB at 32^3) are copied by the tasks, in parallel.
  out.depth.resize(t.depth.size());
  // The sky per row: row r is channel r % 3, so sky coefficient j repeats (r, g, b) along the row
  // and the product below is a plain multiply-add over contiguous floats (vectorised).
  std::vector<float> skyRows(skyN * rows);
  for (std::size_t j = 0; j < skyN; ++j)
    for (std::size_t r = 0; r < rows; ++r) skyRows[j * rows + r] = float(sky.coeffs[j][int(r % 3)]);
  const float* k = t.constant.data();
  const float* T = t.transfer.data();
  float* coeffs = out.coeffs.data();
  float* gradients = t.hasGradients ? out.gradients.data() : nullptr;
  const std::size_t tasks = (probes + kProbesPerTask - 1) / kProbesPerTask;
  detail::parallelFor(std::size_t(0), tasks, [&](std::size_t task) {
    const std::size_t begin = task * kProbesPerTask;
    const std::size_t end = std::min(probes, begin + kProbesPerTask);
    if (!t.depth.empty())
      std::copy(t.depth.begin() + std::ptrdiff_t(begin * 12),
                t.depth.begin() + std::ptrdiff_t(end * 12),
                out.depth.begin() + std::ptrdiff_t(begin * 12));
    // All of a probe's rows in one pass over each of its transfer columns, into a local block
    // that is then split into coefficients and gradients. Two passes (coefficient rows, then
    // gradient rows) read each column in two pieces, which the hardware prefetcher followed
    // badly: a 32^3 relight with gradients took 1.8x as long (BM_RelightTransferVolume, 2-vCPU
    // AMD EPYC, both cores).
    float stackBlock[kStackRows];
    std::vector<float> heapBlock(gradients && rows > kStackRows ? rows : 0);
    float* block = heapBlock.empty() ? stackBlock : heapBlock.data();
    for (std::size_t p = begin; p < end; ++p) {
      float* dst = gradients ? block : coeffs + p * radianceRows;
      const float* kp = k + p * rows;
      for (std::size_t r = 0; r < rows; ++r) dst[r] = kp[r];
      for (std::size_t j = 0; j < skyN; ++j) {
        const float* Tj = T + (p * skyN + j) * rows;
        const float* sj = skyRows.data() + j * rows;
        for (std::size_t r = 0; r < rows; ++r) dst[r] += Tj[r] * sj[r];
      }
      if (gradients) {
        std::copy_n(block, radianceRows, coeffs + p * radianceRows);
        std::copy_n(block + radianceRows, 3 * radianceRows, gradients + p * 3 * radianceRows);
      }
    }
  });
}

void copyProbes(const TransferVolume& from, std::size_t begin, std::size_t end,
                TransferVolume& to) {
  if (from.grid.dims != to.grid.dims || from.grid.order != to.grid.order ||
      from.skyOrder != to.skyOrder || from.hasGradients != to.hasGradients ||
      from.constant.size() != to.constant.size() || from.transfer.size() != to.transfer.size() ||
      from.valid.size() != to.valid.size() || from.depth.size() != to.depth.size() || begin > end ||
      end > from.grid.probeCount())
    throw Error("transfer volume: probes copied between volumes of different shapes");
  const std::size_t rows = from.rowsPerProbe(), skyN = from.skyCoeffs();
  auto copy = [&](const auto& a, auto& b, std::size_t perProbe) {
    std::copy(a.begin() + std::ptrdiff_t(begin * perProbe),
              a.begin() + std::ptrdiff_t(end * perProbe),
              b.begin() + std::ptrdiff_t(begin * perProbe));
  };
  copy(from.constant, to.constant, rows);
  copy(from.transfer, to.transfer, skyN * rows);
  copy(from.valid, to.valid, 1);
  if (!from.depth.empty()) copy(from.depth, to.depth, 12);
}

RadianceVolume transferColumn(const TransferVolume& t, std::size_t column) {
  checkTransferVolume(t);
  if (column > t.skyCoeffs()) throw Error("transfer volume: no column " + std::to_string(column));
  RadianceVolume v(t.grid, t.hasGradients);
  const std::size_t probes = t.grid.probeCount(), rows = t.rowsPerProbe(), skyN = t.skyCoeffs();
  const std::size_t radianceRows = std::size_t(t.grid.order) * t.grid.order * 3;
  for (std::size_t p = 0; p < probes; ++p) {
    const float* row = column == 0 ? t.constant.data() + p * rows
                                   : t.transfer.data() + (p * skyN + column - 1) * rows;
    std::copy_n(row, radianceRows, v.coeffs.begin() + std::ptrdiff_t(p * radianceRows));
    if (t.hasGradients)
      std::copy_n(row + radianceRows, 3 * radianceRows,
                  v.gradients.begin() + std::ptrdiff_t(p * 3 * radianceRows));
  }
  v.valid = t.valid;
  v.depth = t.depth;
  v.bake = t.bake;
  return v;
}

RadianceVolume relight(const TransferVolume& t, const ShRgb& sky) {
  RadianceVolume out(t.grid, t.hasGradients);
  relight(t, sky, out);
  return out;
}

} // namespace prtlight
