#include <prtlight/testing/fixtures.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <random>

#include <stdexcept>
#include <system_error>

#include <glm/geometric.hpp>

#include <prtlight/lighting/envmap.hpp>

#include <unistd.h>

namespace prtlight::testing {

namespace {
// Made with mkdtemp, not from getpid() alone: CI runs the suite once per sanitizer, PIDs are
// recycled between the runs, and an output left behind by an earlier run made a later test fail.
class ScratchFolder {
public:
  ScratchFolder() {
    const fs::path parent = fs::temp_directory_path() / "prtlight-tests";
    fs::create_directories(parent);
    std::string pattern = (parent / "run-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("cannot create a scratch folder under " + parent.string());
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const fs::path& path() const { return path_; }

private:
  fs::path path_;
};
} // namespace

const fs::path& scratchFolder() {
  static const ScratchFolder folder;
  return folder.path();
}

fs::path scratch(const std::string& name) {
  return scratchFolder() / name;
}

Mesh box(const glm::vec3& lo, const glm::vec3& hi, bool inward) {
  Mesh m;
  const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                          {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                          {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  // Outward counter-clockwise quads.
  const int q[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                       {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  for (const auto& f : q) {
    const std::uint32_t base = std::uint32_t(m.positions.size());
    glm::vec3 n = glm::normalize(glm::cross(c[f[1]] - c[f[0]], c[f[2]] - c[f[0]]));
    if (inward) n = -n;
    for (int k = 0; k < 4; ++k) m.positions.push_back(c[f[k]]), m.normals.push_back(n);
    if (inward)
      m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
    else
      m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

namespace {

// Adds quad a b c d (counter-clockwise seen from its front) as two triangles.
void addQuad(Mesh& m, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
  const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
  const auto base = std::uint32_t(m.positions.size());
  for (const glm::vec3& v : {a, b, c, d}) {
    m.positions.push_back(v);
    m.normals.push_back(n);
  }
  for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + k);
}

} // namespace

Scene roomWithSkylight(float h) {
  Scene s;
  s.materials = {Material{"walls", glm::vec3(0.7f)},
                 Material{"block", glm::vec3(0.6f, 0.5f, 0.4f)}};
  Mesh m;
  addQuad(m, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1});   // floor
  addQuad(m, {-1, 0, -1}, {-1, 2, -1}, {-1, 2, 1}, {-1, 0, 1}); // x = -1
  addQuad(m, {1, 0, -1}, {1, 0, 1}, {1, 2, 1}, {1, 2, -1});     // x = +1
  addQuad(m, {-1, 0, -1}, {1, 0, -1}, {1, 2, -1}, {-1, 2, -1}); // z = -1
  addQuad(m, {-1, 0, 1}, {-1, 2, 1}, {1, 2, 1}, {1, 0, 1});     // z = +1
  auto ceiling = [&](float x0, float z0, float x1, float z1) {
    addQuad(m, {x0, 2, z0}, {x1, 2, z0}, {x1, 2, z1}, {x0, 2, z1});
  };
  ceiling(-1, -1, 1, -h); // around the opening
  ceiling(-1, h, 1, 1);
  ceiling(-1, -h, -h, h);
  ceiling(h, -h, 1, h);
  s.meshes.push_back(m);
  Mesh block = box({-0.5f, 0.0f, -0.6f}, {0.0f, 0.7f, -0.1f}, false);
  block.material = 1;
  s.meshes.push_back(block);
  s.environment = ShRgb(1);
  s.environment.coeffs[0] = glm::dvec3(3.0 * 2.0 * std::sqrt(std::numbers::pi));
  s.sphericalLights.push_back({glm::vec3(0.5f, 1.2f, 0.4f), 0.08f, glm::vec3(40.0f)});
  s.camera.position = {0.3f, 1.1f, 0.95f};
  s.camera.target = {-0.3f, 0.5f, -1.0f};
  s.camera.fovYDegrees = 70.0f;
  return s;
}

double energy(const ShRgb& c) {
  double e = 0;
  for (const auto& v : c.coeffs) e += v.x * v.x + v.y * v.y + v.z * v.z;
  return std::sqrt(e);
}

RadianceVolume noisyVolume(glm::ivec3 dims, int order) {
  VolumeGrid g;
  g.boundsMin = {-2, -1, 0};
  g.boundsMax = {2, 1, 3};
  g.dims = dims;
  g.order = order;
  RadianceVolume v(g, true);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (auto& c : v.coeffs) c = u(rng);
  for (auto& c : v.gradients) c = u(rng);
  for (std::size_t p = 0; p < v.valid.size(); ++p) v.valid[p] = (p % 11) != 3;
  return v;
}

Mesh floorBelow(const Mesh& mesh) {
  float minY = 1e30f;
  for (const auto& p : mesh.positions) minY = std::min(minY, p.y);
  Mesh floor;
  floor.positions = {{-5, minY, -5}, {5, minY, -5}, {5, minY, 5}, {-5, minY, 5}};
  floor.normals.assign(4, glm::vec3(0, 1, 0));
  floor.indices = {0, 2, 1, 0, 3, 2};
  return floor;
}

double relativeRms(const std::vector<glm::vec3>& got, const std::vector<glm::vec3>& truth) {
  double num = 0, den = 0;
  for (std::size_t v = 0; v < got.size(); ++v) {
    const glm::dvec3 d = glm::dvec3(got[v]) - glm::dvec3(truth[v]);
    num += glm::dot(d, d);
    den += glm::dot(glm::dvec3(truth[v]), glm::dvec3(truth[v]));
  }
  return std::sqrt(num / den);
}

ShRgb sphereLightMonteCarlo(const glm::dvec3& c, double r, double radiance, const glm::dvec3& q,
                            int order, int samples, unsigned seed) {
  return projectMonteCarlo(
      [&](const glm::dvec3& w) {
        const glm::dvec3 oc = c - q;
        const double b = glm::dot(oc, w);
        return (b > 0 && b * b - glm::dot(oc, oc) + r * r >= 0) ? glm::dvec3(radiance)
                                                                : glm::dvec3(0.0);
      },
      order, samples, seed);
}

std::size_t countEnv(const char* name, std::size_t fallback) {
  const char* s = std::getenv(name);
  return s ? std::size_t(std::stoull(s)) : fallback;
}

} // namespace prtlight::testing
