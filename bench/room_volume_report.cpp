// The end-to-end room figure of docs/volume.md, as CSV on stdout: the room with a skylight
// (testing::roomWithSkylight) lit only through a 5^3 volume looked up per pixel by cpu_ref,
// against the reference renderer in full mode (3 reflections, 1024 spp), for the baked volume
// (2 bounces; limited neighbour or analytic gradients, unlimited analytic ones, none) and for an
// ideal grid (limited neighbour gradients, none): the same probes
// filled with the reference's own incident light, each probe's order-3 radiance SH fitted by
// least squares to the reference's band-limited irradiance at 26 normals (so an order-3 probe
// that is right where it stands), with limited neighbour gradients. Errors: mean-brightness ratio
// and relative RMS with the reference's noise taken out in quadrature.
// Usage: prtlight_room_volume_report > docs/data/room_volume.csv (a few minutes).
// With a scene file (its "volume" section, its camera): prtlight_room_volume_report SCENE [SIZE
// [BOUNCES [ESTIMATES]]] (ESTIMATES per normal for the ideal grid, 20,000 by default) bakes it as
// `prtlight bake --content sky-indirect --face 16` does, its spherical lights drawn per pixel, and
// the ideal grid is the reference's incident light less those lights' direct light (a scene of the
// lights alone, every surface black and unlit).
#include <prtlight/bake/bake.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/sh/sh.hpp>
#include <prtlight/testing/fixtures.hpp>
#include <prtlight/volume/volume.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "core/internal/least_squares.hpp"

using namespace prtlight;

namespace {

using reference::Score;
using reference::score;

Image throughVolume(const Scene& s, RadianceVolume v, int size) {
  if (v.bake.content != VolumeContent::Everything)
    return cpu_ref::render(litThroughVolume(s, std::make_shared<RadianceVolume>(std::move(v))),
                           size, size);
  Scene lit = s;
  lit.environment = ShRgb();
  lit.sphericalLights.clear();
  lit.lightingVolume = std::make_shared<RadianceVolume>(std::move(v));
  return cpu_ref::render(lit, size, size);
}

// What a sky + indirect volume leaves out: the direct light of the lights it draws per pixel.
Scene perPixelLightsAlone(const Scene& s, const BakeRecord& record) {
  Scene lights = s;
  lights.environment = ShRgb(s.environment.order);
  lights.environmentSources.clear();
  lights.environmentDetail = ShRgb();
  lights.sphericalLights.clear();
  for (std::size_t li = 0; li < s.sphericalLights.size(); ++li)
    if (li < 32 && (record.perPixelLights & (1u << li)))
      lights.sphericalLights.push_back(s.sphericalLights[li]);
  for (Material& m : lights.materials) {
    m.albedo = glm::vec3(0.0f); // cut-outs keep their texture's alpha
    m.emission = glm::vec3(0.0f);
    m.emissionTexture = nullptr;
  }
  return lights;
}

} // namespace

int main(int argc, char** argv) {
  const bool fromFile = argc > 1;
  const Scene s = fromFile ? io::loadScene(argv[1]) : testing::roomWithSkylight();
  const int size = argc > 2 ? std::atoi(argv[2]) : fromFile ? 80 : 96;
  const int bounces = argc > 3 ? std::atoi(argv[3]) : fromFile ? 8 : 2;
  const int estimates = argc > 4 ? std::atoi(argv[4]) : 20000;
  if (size < 1 || bounces < 1 || estimates < 1) {
    std::fprintf(stderr,
                 "usage: prtlight_room_volume_report [SCENE [SIZE [BOUNCES [ESTIMATES]]]]\n");
    return 2;
  }
  bake::BakeSettings settings;
  if (fromFile) {
    if (!s.volume) {
      std::fprintf(stderr, "%s has no \"volume\" section\n", argv[1]);
      return 1;
    }
    for (const EnvironmentSource& src : s.environmentSources)
      if (src.kind == EnvironmentSource::Kind::Directional ||
          src.kind == EnvironmentSource::Kind::Disc) {
        std::fprintf(stderr, "directional and disc skies are not split here\n");
        return 1;
      }
    settings.grid = *s.volume;
    settings.content = VolumeContent::SkyAndIndirect;
  } else {
    settings.grid.boundsMin = {-0.98, 0.02, -0.98};
    settings.grid.boundsMax = {0.98, 1.98, 0.98};
    settings.grid.dims = {5, 5, 5};
  }
  settings.grid.order = 3;
  settings.faceSize = 16;
  settings.bounces = bounces;
  RadianceVolume neighbours = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
  gradientsFromNeighbours(neighbours);
  limitGradients(neighbours);
  settings.analyticGradients = true;
  RadianceVolume analytic = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
  const RadianceVolume analyticUnlimited = analytic;
  limitGradients(analytic);

  // The ideal grid: probe SH fitted to the reference's order-3 irradiance, E(n) = sum A_l L_lm
  // y_lm(n).
  reference::Settings rs;
  rs.mode = reference::Mode::Full;
  rs.bounces = bounces + 1;
  rs.bandLimit = 3;
  const reference::Renderer ref(s, rs);
  const bool split = neighbours.bake.content == VolumeContent::SkyAndIndirect;
  const std::unique_ptr<reference::Renderer> direct =
      split ? std::make_unique<reference::Renderer>(perPixelLightsAlone(s, neighbours.bake), rs)
            : nullptr;
  std::vector<glm::dvec3> normals;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) normals.push_back(glm::normalize(glm::dvec3(x, y, z)));
  std::vector<std::vector<double>> rows;
  for (const auto& n : normals) {
    double yv[9];
    evalBasis(3, n, yv);
    std::vector<double> r(9);
    for (int k = 0; k < 9; ++k) r[k] = clampedCosineFactor(int(std::sqrt(double(k)))) * yv[k];
    rows.push_back(r);
  }
  RadianceVolume ideal = neighbours;
  std::uint64_t stream = 0;
  for (std::size_t p = 0; p < settings.grid.probeCount(); ++p) {
    const glm::dvec3 q = settings.grid.probePosition(p);
    std::vector<double> e[3];
    for (const auto& n : normals) {
      const auto est = ref.irradiance(q, n, estimates, ++stream);
      glm::dvec3 drawn(0.0);
      if (split) drawn = direct->irradiance(q, n, estimates, ++stream).value;
      for (int c = 0; c < 3; ++c) e[c].push_back(est.value[c] - drawn[c]);
    }
    ShRgb probe(3);
    for (int c = 0; c < 3; ++c) {
      const std::vector<double> x = detail::leastSquares(rows, e[c]);
      for (int k = 0; k < 9; ++k) probe.coeffs[k][c] = x[k];
    }
    ideal.setProbe(p, probe);
  }
  gradientsFromNeighbours(ideal);
  limitGradients(ideal);

  rs.bandLimit = 0;
  rs.samplesPerPixel = 1024;
  const reference::Result truth = reference::render(s, size, size, rs);
  std::printf("volume,mean_ratio,relative_rms_without_noise\n");
  // Zero gradients make the gradient-aware lookup trilinear.
  auto trilinear = [](RadianceVolume v) {
    std::fill(v.gradients.begin(), v.gradients.end(), 0.0f);
    return v;
  };
  const RadianceVolume bakedTrilinear = trilinear(neighbours), idealTrilinear = trilinear(ideal);
  const std::pair<const char*, const RadianceVolume*> volumes[] = {
      {"baked_neighbours_limited", &neighbours},        {"baked_analytic_limited", &analytic},
      {"baked_analytic_unlimited", &analyticUnlimited}, {"baked_trilinear", &bakedTrilinear},
      {"ideal_grid_neighbours_limited", &ideal},        {"ideal_grid_trilinear", &idealTrilinear}};
  for (const auto& [name, v] : volumes) {
    const Score sc = score(throughVolume(s, *v, size), truth);
    std::printf("%s,%.4f,%.4f\n", name, sc.brightnessRatio, sc.relativeRms);
  }
}
