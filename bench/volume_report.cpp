// The lookup-error table and plot of docs/volume.md, as CSV on stdout: a spherical light
// (radius 0.3, 1.2 above the volume's centre, no geometry) baked into grids of 3, 5, 9 and 17
// probes per axis over the same box; at 64 random points the lookup is compared with a stratified
// Monte Carlo projection of the true visibility (10^6 samples, a different method from the bake).
// Methods: the nearest probe alone, the nearest probe extrapolated by its gradient (Annen04's
// single sample), trilinear, and gradient-aware trilinear with capture, neighbour or analytic
// (closed-form) gradients.
#include <prtlight/bake/bake.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/testing/fixtures.hpp>
#include <prtlight/volume/volume.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

using namespace prtlight;
using prtlight::testing::sphereLightMonteCarlo;

int main() {
  Scene s;
  const glm::dvec3 c(0.0, 1.2, 0.0);
  const double r = 0.3;
  s.sphericalLights.push_back({glm::vec3(c), float(r), glm::vec3(10.0f)});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<glm::dvec3> points;
  for (int k = 0; k < 64; ++k)
    points.push_back({-0.5 + u(rng), -0.5 + 0.9 * u(rng), -0.5 + u(rng)});
  std::vector<ShRgb> truth;
  for (const auto& q : points)
    truth.push_back(sphereLightMonteCarlo(c, r, 10.0, q, 3, 1'000'000, 7));
  std::printf("probes_per_axis,spacing,method,relative_rms\n");
  for (int dims : {3, 5, 9, 17}) {
    bake::BakeSettings settings;
    settings.grid.boundsMin = {-0.5, -0.5, -0.5};
    settings.grid.boundsMax = {0.5, 0.4, 0.5};
    settings.grid.dims = {dims, dims, dims};
    settings.faceSize = 4; // nothing to hit
    RadianceVolume neighbours = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
    gradientsFromNeighbours(neighbours);
    settings.gradientsFromCaptures = true;
    const RadianceVolume captures = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
    settings.gradientsFromCaptures = false;
    settings.analyticGradients = true; // closed form for the light
    const RadianceVolume analytic = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
    const glm::dvec3 sp = settings.grid.spacing();
    double err[7] = {}, norm = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const glm::dvec3 q = points[k];
      // The nearest probe, and its first-order extrapolation to q.
      glm::ivec3 ijk;
      for (int a = 0; a < 3; ++a)
        ijk[a] =
            std::clamp(int(std::lround((q[a] - settings.grid.boundsMin[a]) / sp[a])), 0, dims - 1);
      const std::size_t p = settings.grid.index(ijk.x, ijk.y, ijk.z);
      const glm::dvec3 d = q - settings.grid.probePosition(p);
      const std::size_t n = captures.coeffsPerProbe();
      ShRgb results[7] = {captures.probe(p),
                          captures.probe(p),
                          lookup(captures, q, LookupMode::Trilinear),
                          lookup(captures, q, LookupMode::Gradient),
                          lookup(neighbours, q, LookupMode::Gradient),
                          analytic.probe(p),
                          lookup(analytic, q, LookupMode::Gradient)};
      for (std::size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) {
          results[1].coeffs[i].x += d[a] * captures.gradients[((p * 3 + a) * n + i) * 3];
          results[5].coeffs[i].x += d[a] * analytic.gradients[((p * 3 + a) * n + i) * 3];
        }
      for (int i = 0; i < 9; ++i) {
        for (int m = 0; m < 7; ++m)
          err[m] += std::pow(results[m].coeffs[i].x - truth[k].coeffs[i].x, 2);
        norm += std::pow(truth[k].coeffs[i].x, 2);
      }
    }
    const char* names[] = {"nearest",
                           "nearest_gradient",
                           "trilinear",
                           "trilinear_gradient_captures",
                           "trilinear_gradient_neighbours",
                           "nearest_gradient_analytic",
                           "trilinear_gradient_analytic"};
    for (int m = 0; m < 7; ++m)
      std::printf("%d,%.4f,%s,%.5f\n", dims, sp.x, names[m], std::sqrt(err[m] / norm));
    std::fflush(stdout);
  }
}
