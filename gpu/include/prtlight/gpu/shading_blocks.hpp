#pragma once
// The step that joins the CPU and the GPU: a Scene packed into the three std140 uniform blocks
// (blocks.hpp) that gl/ uploads and cpu_ref/ reads. Irradiance-convolved (A_l folded in) and in
// float, built once per frame.
#include <prtlight/gpu/blocks.hpp>
#include <prtlight/scene/scene.hpp>

namespace prtlight {

struct ShadingBlocks {
  SphericalLightsBlock lights;
  EnvironmentShBlock environment;
  ProbeSamplesBlock probes;
};

// Throws Error when the scene exceeds a block (too many lights or samples) or the order is not
// 2..5.
ShadingBlocks makeShadingBlocks(const Scene& scene);

} // namespace prtlight
