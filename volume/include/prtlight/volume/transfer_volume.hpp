#pragma once
// Transfer volumes: a fixed scene's radiance volume as a linear function of its distant lighting,
// so that the sky can turn or change without a re-bake (precomputed radiance transfer, Sloan et
// al. 2002; per-probe transfer as in Far Cry 3's deferred radiance transfer volumes, GDC 2012).
// Per probe p and channel c, with the sky l_env in SH of order M and the probe's radiance in SH
// of order N:
//   l_p,c = k_p,c + T_p,c l_env,c        grad l_p,c = grad k_p,c + (grad T_p,c) l_env,c
// T_p,c (N^2 x M^2) carries the sky's visibility from p and its light bounced off the scene's
// surfaces (albedo per channel, so T is per channel); k_p the lights and emissive surfaces, which
// do not move with the sky. A relight is a dense product per probe, cheap enough for every frame.
#include <cstdint>
#include <vector>

#include <prtlight/sh/coeffs.hpp>
#include <prtlight/volume/volume.hpp>

namespace prtlight {

struct TransferVolume {
  VolumeGrid grid;  // grid.order: N, the order of the relit probes
  int skyOrder = 0; // M
  BakeRecord bake;
  bool hasGradients = false;
  // Rows of a probe: its radiance [coeff][rgb] (3 N^2 floats, RadianceVolume::coeffs' layout),
  // then with gradients [axis][coeff][rgb] (9 N^2 more, RadianceVolume::gradients' layout).
  std::vector<float> constant;     // [probe][row]: k_p
  std::vector<float> transfer;     // [probe][sky coeff j][row]: the probe's response to y_j in its
                                   // row's channel (Condon-Shortley basis)
  std::vector<std::uint8_t> valid; // as RadianceVolume
  std::vector<float> depth;        // as RadianceVolume

  std::size_t rowsPerProbe() const {
    return std::size_t(grid.order) * grid.order * (hasGradients ? 12 : 3);
  }
  std::size_t skyCoeffs() const { return std::size_t(skyOrder) * skyOrder; }
};

// Throws Error when the arrays do not match the grid, the sky order is out of 1..kMaxOrder, or a
// value is not finite.
void checkTransferVolume(const TransferVolume& transfer);

// The radiance volume under `sky` (any order and convention: terms past the transfer's sky order
// are dropped, missing ones are zero). `out` is reshaped only when its grid or gradients differ,
// so a per-frame relight into the same volume allocates nothing. Multithreaded over probes;
// the result does not depend on the thread count. Gradients are relit as they were baked: the
// monotonized limiter (limitGradients) is not linear, so apply it to the relit volume if wanted.
void relight(const TransferVolume& transfer, const ShRgb& sky, RadianceVolume& out);
RadianceVolume relight(const TransferVolume& transfer, const ShRgb& sky);

// Copies probes [begin, end) of `from` into `to`, a transfer volume of the same shape (shards,
// checkpoint pieces). Throws Error for another shape or range.
void copyProbes(const TransferVolume& from, std::size_t begin, std::size_t end, TransferVolume& to);

// Column 0 (k: lights and emission) or column j + 1 (the response to sky basis function y_j) of
// a transfer volume as a radiance volume, with its gradients when the transfer has them, and the
// transfer's validity and depth. Anything linear in the probes (neighbour gradients, the volume
// texture's packing) can be applied per column and summed with the sky's weights.
RadianceVolume transferColumn(const TransferVolume& transfer, std::size_t column);

} // namespace prtlight
