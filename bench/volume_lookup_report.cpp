// The gradient-safety table of docs/volume.md, as CSV on stdout: off-grid lookup error of baked
// volumes against the reference renderer (prtlight::reference, band-limited to order 3, so the
// truth is the order-3 irradiance of the true incident light at each point). Scenes:
//   open_lights: two spherical lights, no geometry (smooth fields, where gradients should help);
//   shadow_edge: a spherical light above a black plate whose edge casts a shadow across the grid;
//   room_skylight: the room of BakeTransport.RoomWithASkylightThroughTheVolume (sky through a
//                  skylight, a block, a light, 2 bounces).
// At 64 random points per scene (none inside geometry or within two radii of a light), irradiance
// for the 6 axis normals (red channel). Errors: relative RMS over all points and normals (bright
// points near lights dominate it), and the mean over points of each point's relative RMS over
// its normals (norm floored at 1 % of the mean, for points in full shadow). Methods: trilinear,
// gradient-aware trilinear with neighbour or analytic gradients, each with and without the slope
// limiter (limitGradients). Usage: prtlight_volume_lookup_report >
// docs/data/volume_gradient_safety.csv (about 10 min).
#include <prtlight/bake/bake.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/testing/fixtures.hpp>
#include <prtlight/volume/volume.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

using namespace prtlight;

namespace {

struct Case {
  std::string name;
  Scene scene;
  glm::dvec3 lo, hi; // grid box
  int bounces = 0;
  int samples = 20000; // reference estimates per point and normal
};

Case openLights() {
  Case c{"open_lights", {}, {-0.5, -0.5, -0.5}, {0.5, 0.4, 0.5}};
  c.scene.sphericalLights.push_back({glm::vec3(0.0f, 1.2f, 0.0f), 0.3f, glm::vec3(10.0f)});
  c.scene.sphericalLights.push_back({glm::vec3(0.9f, 0.1f, -0.7f), 0.1f, glm::vec3(30.0f)});
  return c;
}

Case shadowEdge() {
  Case c{"shadow_edge", {}, {-0.5, -0.5, -0.5}, {0.5, 0.4, 0.5}};
  c.scene.materials = {Material{"black", glm::vec3(0.0f)}};
  c.scene.meshes.push_back(testing::box({-2.0f, 0.6f, -2.0f}, {0.1f, 0.65f, 2.0f}, false));
  c.scene.sphericalLights.push_back({glm::vec3(0.0f, 1.6f, 0.0f), 0.2f, glm::vec3(20.0f)});
  return c;
}

Case roomSkylight() {
  return {"room_skylight", testing::roomWithSkylight(), {-0.98, 0.02, -0.98}, {0.98, 1.98, 0.98}, 2,
          100000};
}

const glm::dvec3 kAxes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

bool insideAnyMesh(const Scene& s, const glm::dvec3& q) {
  for (const Mesh& m : s.meshes) {
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec3 d = hi - lo;
    const bool flat = d.x < 0.01f || d.y < 0.01f || d.z < 0.01f;
    if (flat || (d.x > 1.9f && d.y > 1.9f)) continue; // a wall or the room itself
    if (glm::all(glm::greaterThan(glm::vec3(q), lo - 0.02f)) &&
        glm::all(glm::lessThan(glm::vec3(q), hi + 0.02f)))
      return true;
  }
  return false;
}

} // namespace

int main() {
  std::printf("scene,probes_per_axis,method,relative_rms,mean_point_error,reference_noise\n");
  for (Case c : {openLights(), shadowEdge(), roomSkylight()}) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<glm::dvec3> points;
    while (points.size() < 64) {
      const glm::dvec3 q = c.lo + glm::dvec3(u(rng), u(rng), u(rng)) * (c.hi - c.lo);
      bool nearLight = false;
      for (const auto& l : c.scene.sphericalLights)
        nearLight = nearLight || glm::length(q - glm::dvec3(l.position)) < 2.0 * l.radius;
      if (!insideAnyMesh(c.scene, q) && !nearLight) points.push_back(q);
    }
    reference::Settings rs;
    rs.mode = reference::Mode::Full;
    rs.bounces = c.bounces + 1;
    rs.bandLimit = 3;
    const reference::Renderer ref(c.scene, rs);
    std::vector<double> truth, pointNorm;
    double noise = 0;
    std::uint64_t stream = 0;
    for (const auto& q : points) {
      double norm = 0, noise2 = 0;
      for (const auto& n : kAxes) {
        const auto e = ref.irradiance(q, n, c.samples, ++stream);
        truth.push_back(e.value.x);
        noise2 += e.standardError.x * e.standardError.x;
        norm += e.value.x * e.value.x;
      }
      pointNorm.push_back(norm);
      noise += noise2;
    }
    double norm = 0;
    for (double v : pointNorm) norm += v;
    noise = std::sqrt(noise / norm);
    const double floorNorm = 0.01 * norm / double(points.size());
    for (int dims : {3, 5, 9}) {
      bake::BakeSettings settings;
      settings.grid.boundsMin = c.lo;
      settings.grid.boundsMax = c.hi;
      settings.grid.dims = {dims, dims, dims};
      settings.grid.order = 3;
      settings.faceSize = 16;
      settings.bounces = c.bounces;
      RadianceVolume neighbours =
          bake::bakeVolume(c.scene, settings, 0, settings.grid.probeCount());
      gradientsFromNeighbours(neighbours);
      RadianceVolume neighboursLimited = neighbours;
      limitGradients(neighboursLimited);
      settings.analyticGradients = true;
      RadianceVolume analytic = bake::bakeVolume(c.scene, settings, 0, settings.grid.probeCount());
      RadianceVolume analyticLimited = analytic;
      limitGradients(analyticLimited);
      // The full first-order extrapolation at every corner (Annen04's step, the blend before
      // kGradientBlendWeight): the library blends with half the gradient, so double it.
      auto full = [](RadianceVolume v) {
        for (float& g : v.gradients) g = float(g / kGradientBlendWeight);
        return v;
      };
      const RadianceVolume neighboursFull = full(neighbours),
                           neighboursLimitedFull = full(neighboursLimited),
                           analyticFull = full(analytic),
                           analyticLimitedFull = full(analyticLimited);
      struct Method {
        const char* name;
        const RadianceVolume* volume;
        LookupMode mode;
      };
      const Method methods[] = {
          {"trilinear", &neighbours, LookupMode::Trilinear},
          {"gradient_neighbours", &neighbours, LookupMode::Gradient},
          {"gradient_neighbours_limited", &neighboursLimited, LookupMode::Gradient},
          {"gradient_analytic", &analytic, LookupMode::Gradient},
          {"gradient_analytic_limited", &analyticLimited, LookupMode::Gradient},
          {"full_step_neighbours", &neighboursFull, LookupMode::Gradient},
          {"full_step_neighbours_limited", &neighboursLimitedFull, LookupMode::Gradient},
          {"full_step_analytic", &analyticFull, LookupMode::Gradient},
          {"full_step_analytic_limited", &analyticLimitedFull, LookupMode::Gradient}};
      for (const Method& m : methods) {
        double err = 0, perPoint = 0;
        std::size_t k = 0;
        for (std::size_t p = 0; p < points.size(); ++p) {
          const ShRgb l = lookup(*m.volume, points[p], m.mode);
          double e2 = 0;
          for (const auto& n : kAxes) e2 += std::pow(evalIrradiance(l, n).x - truth[k++], 2);
          err += e2;
          perPoint += std::sqrt(e2 / std::max(pointNorm[p], floorNorm)) / double(points.size());
        }
        std::printf("%s,%d,%s,%.5f,%.5f,%.5f\n", c.name.c_str(), dims, m.name,
                    std::sqrt(err / norm), perPoint, noise);
        std::fflush(stdout);
      }
    }
  }
}
