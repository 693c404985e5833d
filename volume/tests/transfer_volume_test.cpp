// relight()'s own arithmetic on synthetic transfer volumes, against the defining sum
// l_p = k_p + sum_j T_pj s_j written out in double precision (bake/tests has the re-bake checks).
#include <prtlight/volume/transfer_volume.hpp>

#include <random>

#include <gtest/gtest.h>

#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;

namespace {

TransferVolume randomTransfer(glm::ivec3 dims, int order, int skyOrder, bool gradients, bool depth,
                              unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  TransferVolume t;
  t.grid.boundsMin = glm::dvec3(0.0);
  t.grid.boundsMax = glm::dvec3(1.0);
  t.grid.dims = dims;
  t.grid.order = order;
  t.skyOrder = skyOrder;
  t.hasGradients = gradients;
  const std::size_t probes = t.grid.probeCount(), rows = t.rowsPerProbe();
  t.constant.resize(probes * rows);
  t.transfer.resize(probes * rows * t.skyCoeffs());
  for (float& f : t.constant) f = u(rng);
  for (float& f : t.transfer) f = u(rng);
  t.valid.resize(probes);
  for (auto& v : t.valid) v = std::uint8_t(rng() & 1);
  if (depth) {
    t.depth.resize(probes * 12);
    for (float& f : t.depth) f = u(rng) + 2.0f;
  }
  return t;
}

// Every coefficient and gradient of `out` against the sum in double; the worst relative error.
double worstError(const TransferVolume& t, const ShRgb& sky, const RadianceVolume& out) {
  const std::size_t probes = t.grid.probeCount(), rows = t.rowsPerProbe(), skyN = t.skyCoeffs();
  const std::size_t radianceRows = std::size_t(t.grid.order) * t.grid.order * 3;
  double worst = 0.0;
  for (std::size_t p = 0; p < probes; ++p)
    for (std::size_t r = 0; r < rows; ++r) {
      double sum = t.constant[p * rows + r], scale = std::abs(sum);
      for (std::size_t j = 0; j < skyN; ++j) {
        const double term =
            double(t.transfer[(p * skyN + j) * rows + r]) * sky.coeffs[j][int(r % 3)];
        sum += term;
        scale += std::abs(term);
      }
      const float got = r < radianceRows ? out.coeffs[p * radianceRows + r]
                                         : out.gradients[p * 3 * radianceRows + r - radianceRows];
      worst = std::max(worst, std::abs(got - sum) / scale);
    }
  return worst;
}

ShRgb randomSky(int order, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ShRgb sky(order);
  for (auto& c : sky.coeffs) c = {u(rng), u(rng), u(rng)};
  return sky;
}

} // namespace

// Grids whose probe counts are not whole tasks (60, 33, 2, 1), with and without gradients and depth
// (order 9 with gradients: more rows than the task's stack block),
// relit into fresh volumes and into one reused across shapes: every row, validity and depth.
TEST(TransferRelight, EveryRowIsTheSumOverTheSkyAcrossShapesAndReuse) {
  RadianceVolume reused;
  for (const auto& [dims, order, gradients, depth] :
       {std::tuple{glm::ivec3(5, 4, 3), 3, true, true},
        std::tuple{glm::ivec3(3, 11, 1), 2, false, true},
        std::tuple{glm::ivec3(5, 4, 3), 3, false, false}, std::tuple{glm::ivec3(1), 4, true, false},
        std::tuple{glm::ivec3(3, 11, 1), 5, true, true},
        std::tuple{glm::ivec3(2, 1, 1), 9, true, true}}) {
    const TransferVolume t =
        randomTransfer(dims, order, 3, gradients, depth, unsigned(order * 10 + dims.y));
    const ShRgb sky = randomSky(3, unsigned(dims.x));
    const RadianceVolume fresh = relight(t, sky);
    relight(t, sky, reused);
    for (const RadianceVolume* out : {&fresh, static_cast<const RadianceVolume*>(&reused)}) {
      EXPECT_EQ(out->valid, t.valid);
      EXPECT_EQ(out->depth, t.depth);
      EXPECT_EQ(out->gradients.size(), gradients ? 3 * out->coeffs.size() : 0);
      PRTLIGHT_EXPECT_LE_BOUND(
          worstError(t, sky, *out), 1e-6,
          "float sums of 10 terms of magnitude <= 1, relative to their sum of |.|");
    }
  }
}
