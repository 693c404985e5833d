#include <prtlight/bake/moving_lights.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "core/internal/parallel_for.hpp"

namespace prtlight::bake {

namespace {

Scene geometryOnly(const Scene& s) {
  Scene g;
  g.meshes = s.meshes;
  g.materials = s.materials;
  return g;
}

std::size_t rowsPerProbe(const VolumeGrid& g, bool gradients) {
  return std::size_t(g.order) * g.order * (gradients ? 12 : 3);
}

} // namespace

MovingLightProbes::MovingLightProbes(const Scene& fixedScene, const VolumeGrid& grid, int samples,
                                     bool gradients, int skyOrder)
    : scene_(geometryOnly(fixedScene)), rays_(scene_), grid_(grid), samples_(samples),
      gradients_(gradients), skyOrder_(skyOrder) {
  checkGrid(grid);
  if (samples < 1 || samples > 65536)
    throw Error("moving lights: samples per light must be within 1..65536");
  if (gradients && grid.order > 5)
    throw Error("moving lights: gradients are available for orders 1..5");
  if (skyOrder < 0 || skyOrder > kMaxOrder) throw Error("moving lights: bad sky order");
  rows_.assign(grid.probeCount() * rowsPerProbe(grid, gradients), 0.0f);
  hiddenSky_.assign(grid.probeCount() * std::size_t(grid.order) * grid.order * skyOrder * skyOrder,
                    0.0f);
}

void MovingLightProbes::setLights(std::vector<SphericalLightSource> lights) {
  for (const auto& l : lights) {
    const bool finite = std::isfinite(l.position.x) && std::isfinite(l.position.y) &&
                        std::isfinite(l.position.z) && std::isfinite(l.radius) &&
                        std::isfinite(l.radiance.x) && std::isfinite(l.radiance.y) &&
                        std::isfinite(l.radiance.z);
    if (!finite || l.radius < 0.0f || l.radiance.x < 0.0f || l.radiance.y < 0.0f ||
        l.radiance.z < 0.0f)
      throw Error("moving lights: a light with a non-finite or negative position, radius or "
                  "radiance");
  }
  scene_.sphericalLights = std::move(lights);
}

std::size_t MovingLightProbes::update(std::size_t budget) {
  const std::size_t probes = grid_.probeCount(), count = std::min(budget, probes);
  const std::size_t rows = rowsPerProbe(grid_, gradients_),
                    n = std::size_t(grid_.order) * grid_.order;
  const std::size_t first = cursor_;
  detail::parallelFor(std::size_t(0), count, [&](std::size_t k) {
    const std::size_t p = (first + k) % probes;
    const glm::dvec3 at = grid_.probePosition(p);
    ShRgb sum(grid_.order);
    std::array<ShRgb, 3> grad{ShRgb(grid_.order), ShRgb(grid_.order), ShRgb(grid_.order)};
    const std::size_t skyN = std::size_t(skyOrder_) * skyOrder_;
    float* hidden = hiddenSky_.data() + p * n * skyN;
    std::fill(hidden, hidden + n * skyN, 0.0f);
    std::vector<double> yi(n), yj(skyN);
    CapSamples caps;
    for (int li = 0; li < int(scene_.sphericalLights.size()); ++li) {
      double visible = 0.0;
      sum += visibleSphereLight(rays_, scene_, li, at, grid_.order, samples_, visible,
                                skyN > 0 ? &caps : nullptr);
      // The sky past the light, along its unblocked directions: seen in the transfer's relight,
      // hidden in the scene with the light.
      const SphericalLightSource& light = scene_.sphericalLights[std::size_t(li)];
      for (const glm::dvec3& w : caps.directions) {
        const glm::dvec3 oc = glm::dvec3(light.position) - at;
        const double b = glm::dot(oc, w),
                     disc = b * b - glm::dot(oc, oc) + double(light.radius) * light.radius;
        const double exit = b + std::sqrt(std::max(0.0, disc));
        if (rays_.occluded(glm::vec3(at + exit * w), glm::vec3(w), 1e30f)) continue;
        evalBasis(grid_.order, w, yi.data());
        evalBasis(skyOrder_, w, yj.data());
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = 0; j < skyN; ++j)
            hidden[i * skyN + j] += float(yi[i] * yj[j] * caps.weight);
      }
      caps = {};
      if (!gradients_ || visible <= 0.0) continue;
      const SphericalLightSource& l = scene_.sphericalLights[std::size_t(li)];
      auto g = sphereLightGradient(grid_.order, glm::dvec3(l.position), l.radius, at,
                                   glm::dvec3(l.radiance));
      for (int a = 0; a < 3; ++a) {
        g[a] *= visible;
        grad[a] += g[a];
      }
    }
    float* row = rows_.data() + p * rows;
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        row[3 * i + c] = float(sum.coeffs[i][c]);
        if (gradients_)
          for (int a = 0; a < 3; ++a)
            row[3 * n * (1 + a) + 3 * i + c] = float(grad[a].coeffs[i][c]);
      }
  });
  cursor_ = (first + count) % probes;
  ++calls_;
  return count;
}

void MovingLightProbes::addTo(RadianceVolume& relit, const ShRgb& skyIn) const {
  if (relit.grid.dims != grid_.dims || relit.grid.order != grid_.order ||
      relit.grid.boundsMin != grid_.boundsMin || relit.grid.boundsMax != grid_.boundsMax)
    throw Error("moving lights: the volume is on another grid");
  const std::size_t rows = rowsPerProbe(grid_, gradients_),
                    n3 = std::size_t(grid_.order) * grid_.order * 3;
  const bool withGradients = gradients_ && !relit.gradients.empty();
  const std::size_t skyN = std::size_t(skyOrder_) * skyOrder_, n = n3 / 3;
  const ShRgb sky =
      skyN > 0 ? withOrder(toConvention(skyIn, ShConvention::CondonShortley), skyOrder_) : ShRgb();
  for (std::size_t p = 0; p < grid_.probeCount(); ++p) {
    const float* row = rows_.data() + p * rows;
    float* c = relit.coeffs.data() + p * n3;
    for (std::size_t i = 0; i < n3; ++i) c[i] += row[i];
    const float* hidden = hiddenSky_.data() + p * n * skyN;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < skyN; ++j)
        for (int ch = 0; ch < 3; ++ch)
          c[3 * i + std::size_t(ch)] -= float(hidden[i * skyN + j] * sky.coeffs[j][ch]);
    if (withGradients) {
      float* g = relit.gradients.data() + p * 3 * n3;
      for (std::size_t i = 0; i < 3 * n3; ++i) g[i] += row[n3 + i];
    }
  }
}

} // namespace prtlight::bake
