#include <prtlight/bake/bake.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <thread>

#include "core/internal/parallel_for.hpp"
#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

namespace prtlight::bake {

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<int> materialOfGeometry;
  std::vector<bool> doubleSidedGeometry;
  struct Masked {
    const Scene* scene;
    const Mesh* mesh;
  };
  std::vector<std::unique_ptr<Masked>> masked; // user data of the cut-out meshes' filters
};

namespace {

// Embree's filter for meshes with cut-outs (Material::alphaMask): a hit where the material is cut
// out is no hit, so rays and shadow rays go on through it.
void skipCutOuts(const RTCFilterFunctionNArguments* args) {
  const auto* m = static_cast<const RayScene::Impl::Masked*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    if (cutOut(*m->scene, *m->mesh, prim, RTCHitN_u(args->hit, args->N, i),
               RTCHitN_v(args->hit, args->N, i)))
      args->valid[i] = 0;
  }
}

} // namespace

RayScene::RayScene(const Scene& s) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("Embree: cannot create a device");
  impl_->scene = rtcNewScene(impl_->device);
  // Watertight: in Embree's default mode rays slip through the shared edges of a closed room
  // (1.7 % of a bounce's sky rays inside a closed box; TransferVolume.WhiteFurnaceInAClosedRoom).
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  for (const Mesh& m : s.meshes) {
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.positions.size()));
    for (std::size_t i = 0; i < m.positions.size(); ++i)
      v[3 * i] = m.positions[i].x, v[3 * i + 1] = m.positions[i].y, v[3 * i + 2] = m.positions[i].z;
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.indices.size() / 3));
    std::copy(m.indices.begin(), m.indices.end(), idx);
    if (s.materials[std::size_t(m.material)].alphaMask) {
      impl_->masked.push_back(std::make_unique<Impl::Masked>(Impl::Masked{&s, &m}));
      rtcSetGeometryUserData(g, impl_->masked.back().get());
      rtcSetGeometryIntersectFilterFunction(g, &skipCutOuts);
      rtcSetGeometryOccludedFilterFunction(g, &skipCutOuts);
    }
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
    if (impl_->materialOfGeometry.size() <= id) impl_->materialOfGeometry.resize(id + 1, 0);
    impl_->materialOfGeometry[id] = m.material;
    if (impl_->doubleSidedGeometry.size() <= id) impl_->doubleSidedGeometry.resize(id + 1, false);
    impl_->doubleSidedGeometry[id] = s.materials[std::size_t(m.material)].doubleSided;
  }
  rtcCommitScene(impl_->scene);
}

RayScene::~RayScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

RayScene::Hit RayScene::intersect(const glm::vec3& o, const glm::vec3& d, float maxDistance) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = maxDistance;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.hit = true;
  h.distance = rh.ray.tfar;
  // Embree's Ng follows the counter-clockwise winding's right-hand rule: our outward normal.
  glm::vec3 n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const float len = glm::length(n);
  n = len > 0 ? n / len : glm::vec3(0, 1, 0);
  const bool fromBehind = glm::dot(n, d) > 0.0f;
  h.backFace = fromBehind && !impl_->doubleSidedGeometry[rh.hit.geomID];
  h.normal = fromBehind ? -n : n;
  h.material = impl_->materialOfGeometry[rh.hit.geomID];
  h.mesh = int(rh.hit.geomID);
  h.triangle = int(rh.hit.primID);
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  return h;
}

bool RayScene::occluded(const glm::vec3& o, const glm::vec3& d, float maxDistance) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r{};
  r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
  r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
  r.tnear = 0.0f;
  r.tfar = maxDistance;
  r.mask = 0xFFFFFFFFu;
  rtcOccluded1(impl_->scene, &ctx, &r);
  return r.tfar < 0.0f; // Embree sets tfar to -inf on a hit
}

namespace {

// Per (face size, order): unit texel directions and y_i(w) * Omega, shared by every probe.
struct TexelTable {
  std::vector<glm::vec3> dirs;
  std::vector<double> solidAngle;
  std::vector<float> weightedBasis; // [texel][coeff]
};

TexelTable makeTexels(int faceSize, int order) {
  TexelTable t;
  const int n = coeffCount(order);
  std::vector<double> y(n);
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < faceSize; ++j)
      for (int i = 0; i < faceSize; ++i) {
        const glm::dvec3 d = glm::normalize(cubeTexelDirection(f, faceSize, i, j));
        const double w = cubeTexelSolidAngle(faceSize, i, j);
        evalBasis(order, d, y.data());
        t.dirs.push_back(glm::vec3(d));
        t.solidAngle.push_back(w);
        for (int k = 0; k < n; ++k) t.weightedBasis.push_back(float(y[k] * w));
      }
  return t;
}

constexpr float kRayEpsilon = 1e-4f;
constexpr float kFar = 1e30f;
constexpr double kPi = std::numbers::pi;

// Deterministic per-(probe, texel) random numbers: bakes are a function of the scene and settings,
// whatever the thread count. SplitMix64 (Steele et al. 2014) of a running state.
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

std::uint64_t seedOf(const glm::dvec3& p, std::uint64_t salt) {
  std::uint64_t bits[3];
  std::memcpy(bits, &p, sizeof bits);
  Rng r{salt};
  for (std::uint64_t b : bits) r.state ^= b + 0x632BE59BD9B4E019ull + (r.state << 6);
  r.next();
  return r.state;
}

// An orthonormal frame around n (Duff et al. 2017).
void basisAround(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
  const double sign = std::copysign(1.0, n.z), a = -1.0 / (sign + n.z), c = n.x * n.y * a;
  t = {1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

// Distance along unit d from o to where the ray enters the light's sphere; 0 from inside it,
// +inf when the ray misses it.
double sphereEntry(const glm::dvec3& o, const glm::dvec3& d, const SphericalLightSource& l) {
  const glm::dvec3 oc = glm::dvec3(l.position) - o;
  const double r2 = double(l.radius) * l.radius, c2 = glm::dot(oc, oc);
  if (c2 <= r2) return 0.0;
  const double b = glm::dot(oc, d), disc = b * b - c2 + r2;
  if (b <= 0.0 || disc < 0.0) return std::numeric_limits<double>::infinity();
  return b - std::sqrt(disc);
}

// The nearest light sphere along the ray before maxDistance (index, or -1), skipping `skip`.
int nearestLight(const Scene& scene, const glm::dvec3& o, const glm::dvec3& d, double maxDistance,
                 int skip = -1) {
  int best = -1;
  for (int i = 0; i < int(scene.sphericalLights.size()); ++i) {
    if (i == skip) continue;
    const double t = sphereEntry(o, d, scene.sphericalLights[std::size_t(i)]);
    if (t < maxDistance) maxDistance = t, best = i;
  }
  return best;
}

// Directions over a light's cap seen from o, stratified in (cos theta, phi) so that each carries
// the same solid angle, rotated by (u0, u1) (Cranley-Patterson) for per-texel decorrelation.
struct CapSampler {
  glm::dvec3 axis, t, b;
  double cosMax = 1.0, solidAngle = 0.0, entryScale = 1.0;
  bool inside = false;
  CapSampler(const glm::dvec3& o, const SphericalLightSource& l) {
    const glm::dvec3 oc = glm::dvec3(l.position) - o;
    const double dist = glm::length(oc);
    inside = dist <= l.radius;
    if (inside) return;
    axis = oc / dist;
    basisAround(axis, t, b);
    cosMax = std::sqrt(std::max(0.0, 1.0 - double(l.radius) * l.radius / (dist * dist)));
    solidAngle = 2.0 * kPi * (1.0 - cosMax);
  }
  glm::dvec3 direction(int i, int j, int side, double u0, double u1) const {
    const double a = std::fmod((i + u0) / side, 1.0), c = std::fmod((j + u1) / side, 1.0);
    const double cosT = 1.0 - a * (1.0 - cosMax);
    const double sinT = std::sqrt(std::max(0.0, 1.0 - cosT * cosT));
    const double phi = 2.0 * kPi * c;
    return sinT * std::cos(phi) * t + sinT * std::sin(phi) * b + cosT * axis;
  }
  // Point i of n on a spherical Fibonacci lattice over the cap (equal solid angles, Swinbank &
  // Purser 2006): no grid axis for a straight shadow edge to line up with.
  glm::dvec3 fibonacci(int i, int n) const {
    const double cosT = 1.0 - (i + 0.5) / n * (1.0 - cosMax);
    const double sinT = std::sqrt(std::max(0.0, 1.0 - cosT * cosT));
    const double phi = 2.399963229728653 * i; // 2 pi (1 - 1/golden ratio)
    return sinT * std::cos(phi) * t + sinT * std::sin(phi) * b + cosT * axis;
  }
};

// Whether the segment from o along d to light `index` is free of geometry and of other lights.
bool reachesLight(const RayScene& rays, const Scene& scene, const glm::dvec3& o,
                  const glm::dvec3& d, int index) {
  const double t = sphereEntry(o, d, scene.sphericalLights[std::size_t(index)]);
  if (!std::isfinite(t)) return false; // grazing sample that rounding moved off the sphere
  if (nearestLight(scene, o, d, t, index) >= 0) return false;
  return !rays.occluded(glm::vec3(o), glm::vec3(d), float(t * (1.0 - 1e-6)));
}

// What one bake sums, column by column. A radiance bake has one column: the scene as it is. A
// transfer bake (bakeTransferVolume) has 1 + M^2: the scene without its sky (lights, emission),
// then each sky basis function y_j alone in every channel. All columns share the rays and random
// numbers of one bake, so a transfer bake costs little more than a radiance bake, and its columns
// combine into what a bake under any order-M sky gives.
constexpr int kMaxColumns = 1 + 8 * 8; // sky orders up to 8
using ColumnRadiance = std::array<glm::dvec3, kMaxColumns>;

struct Columns {
  ShRgb sky;             // column 0's sky, Condon-Shortley; order 0: none
  int skyBasisOrder = 0; // M > 0: columns 1..M^2 are lit by y_j alone, lights and emission off
  int count() const { return 1 + skyBasisOrder * skyBasisOrder; }
  bool anySky() const { return sky.order > 0 || skyBasisOrder > 0; }
  int maxOrder() const { return std::max({1, sky.order, skyBasisOrder}); }
  // Column 0's sky less its disc and directional terms (environmentDirectTerms): what a probe of
  // a sky-indirect volume sees of the sky directly.
  ShRgb skyWithoutDirectTerms;
  // L[c] += column c's sky radiance along d; y: scratch for maxOrder()^2 doubles.
  void addSky(const glm::dvec3& d, double* y, glm::dvec3* L) const { addSky(sky, d, y, L); }
  // What a probe ray that escapes sees, for the volume's content.
  void addDirectSky(VolumeContent content, const glm::dvec3& d, double* y, glm::dvec3* L) const {
    if (content == VolumeContent::Everything) addSky(sky, d, y, L);
    if (content == VolumeContent::SkyAndIndirect) addSky(skyWithoutDirectTerms, d, y, L);
  }

private:
  void addSky(const ShRgb& column0, const glm::dvec3& d, double* y, glm::dvec3* L) const {
    if (column0.order > 0) {
      evalBasis(column0.order, d, y);
      for (int k = 0; k < coeffCount(column0.order); ++k) L[0] += y[k] * column0.coeffs[k];
    }
    if (skyBasisOrder > 0) {
      evalBasis(skyBasisOrder, d, y);
      for (int j = 0; j < coeffCount(skyBasisOrder); ++j) L[1 + j] += glm::dvec3(y[j]);
    }
  }
};

void zero(glm::dvec3* v, int n) {
  std::fill(v, v + n, glm::dvec3(0.0));
}

// Direct irradiance at surface point x (normal n, x already offset off the surface) with
// visibility, per column into E: stratified cosine rays to the sky (blocked by geometry and
// lights), and stratified cap directions with a shadow ray each for every spherical light (column
// 0). Per-hit noise averages out over a probe's many texels.
void shadowedDirectIrradiance(const RayScene& rays, const Scene& scene, const Columns& cols,
                              const glm::dvec3& x, const glm::dvec3& n,
                              const BakeSettings& settings, Rng& rng, double* y, glm::dvec3* E) {
  const int columns = cols.count();
  zero(E, columns);
  glm::dvec3 t, b;
  basisAround(n, t, b);
  if (cols.anySky() && settings.bounceSkySamples > 0) {
    const int side = std::max(1, int(std::lround(std::sqrt(double(settings.bounceSkySamples)))));
    const double u0 = rng.uniform(), u1 = rng.uniform();
    ColumnRadiance sum;
    zero(sum.data(), columns);
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j) {
        const double a = std::fmod((i + u0) / side, 1.0), c = std::fmod((j + u1) / side, 1.0);
        const double r = std::sqrt(a), phi = 2.0 * kPi * c;
        const glm::dvec3 d =
            r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0, 1.0 - a)) * n;
        if (nearestLight(scene, x, d, std::numeric_limits<double>::infinity()) >= 0) continue;
        if (rays.occluded(glm::vec3(x), glm::vec3(d), kFar)) continue;
        cols.addSky(d, y, sum.data());
      }
    for (int k = 0; k < columns; ++k) E[k] += kPi * sum[k] / double(side * side); // E = pi <L>
  }
  const int side = std::max(1, int(std::lround(std::sqrt(double(settings.bounceLightSamples)))));
  for (int li = 0; li < int(scene.sphericalLights.size()); ++li) {
    const SphericalLightSource& l = scene.sphericalLights[std::size_t(li)];
    const CapSampler cs(x, l);
    if (cs.inside) continue; // a surface inside a light is not one we light
    const double u0 = rng.uniform(), u1 = rng.uniform();
    if (l.radiance == glm::vec3(0.0f)) continue; // drawn all the same: the streams stay aligned
    double acc = 0.0;
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j) {
        const glm::dvec3 d = cs.direction(i, j, side, u0, u1);
        const double c = glm::dot(d, n);
        if (c > 0.0 && reachesLight(rays, scene, x, d, li)) acc += c;
      }
    E[0] += glm::dvec3(l.radiance) * (cs.solidAngle * acc / double(side * side));
  }
}

// Where a hit reads its material's textures: its uv, and the ray's footprint there. A ray standing
// for solid angle `raySolidAngle` covers about distance^2 omega / cos on the surface, taken as a
// square.
struct HitLookup {
  glm::vec2 uv;
  float footprint;
};
HitLookup textureLookupAt(const Scene& scene, const RayScene::Hit& h, const glm::dvec3& d,
                          double raySolidAngle) {
  const Mesh& mesh = scene.meshes[std::size_t(h.mesh)];
  const double c = std::max(0.05, std::abs(glm::dot(glm::dvec3(h.normal), d)));
  const double worldWidth = double(h.distance) * std::sqrt(raySolidAngle / c);
  return {texcoordAt(mesh, std::size_t(h.triangle), h.u, h.v),
          uvFootprint(mesh, std::size_t(h.triangle), worldWidth)};
}

// The albedo at a hit, its texture filtered to the ray's footprint.
glm::dvec3 albedoAtHit(const Scene& scene, const RayScene::Hit& h, const glm::dvec3& d,
                       double raySolidAngle) {
  const Material& m = scene.materials[std::size_t(h.material)];
  if (!m.albedoTexture) return glm::dvec3(m.albedo);
  const HitLookup at = textureLookupAt(scene, h, d, raySolidAngle);
  return glm::dvec3(m.albedoAt(at.uv, at.footprint));
}

// The emitted radiance at a hit, its texture filtered as the albedo's.
glm::dvec3 emissionAtHit(const Scene& scene, const RayScene::Hit& h, const glm::dvec3& d,
                         double raySolidAngle) {
  const Material& m = scene.materials[std::size_t(h.material)];
  if (!m.emissionTexture) return glm::dvec3(m.emission);
  const HitLookup at = textureLookupAt(scene, h, d, raySolidAngle);
  return glm::dvec3(m.emissionAt(at.uv, at.footprint));
}

// Radiance leaving a front-face hit towards the ray origin at 1 bounce and more, added to L per
// column: albedo/pi times the shadowed direct irradiance there, plus the previous pass's surface
// light (`indirect`, one volume per column, or null).
void addBouncedRadiance(const RayScene& rays, const Scene& scene, const Columns& cols,
                        const BakeSettings& settings, const glm::dvec3& origin, const glm::dvec3& d,
                        const RayScene::Hit& h, double raySolidAngle, Rng& rng, double* y,
                        const RadianceVolume* indirect, glm::dvec3* L) {
  const glm::dvec3 nn(h.normal);
  const glm::dvec3 x = origin + double(h.distance) * d + double(kRayEpsilon) * nn;
  ColumnRadiance e;
  shadowedDirectIrradiance(rays, scene, cols, x, nn, settings, rng, y, e.data());
  const glm::dvec3 albedo = albedoAtHit(scene, h, d, raySolidAngle);
  for (int c = 0; c < cols.count(); ++c) {
    if (indirect) e[c] += evalIrradiance(lookup(indirect[c], x), nn);
    L[c] += albedo * e[c] / kPi;
  }
}

// Whether spherical light li's direct light goes into the probes (bake.hpp, BakeSettings::content).
bool directLightInProbes(const Scene& scene, const BakeSettings& settings, int li) {
  return settings.content == VolumeContent::Everything &&
         scene.sphericalLights[std::size_t(li)].inProbes;
}

// A volume's record names its per-pixel lights in a 32-bit mask (BakeRecord::perPixelLights).
void checkPerPixelLights(const Scene& scene, const BakeSettings& settings) {
  for (std::size_t li = 32; li < scene.sphericalLights.size(); ++li)
    if (!directLightInProbes(scene, settings, int(li)))
      throw Error("spherical light " + std::to_string(li) +
                  " would be drawn per pixel, but a volume records that for its first 32 lights "
                  "only: bake with content everything and every light past the 32nd in the probes "
                  "(\"drawn\": \"probes\")");
}

void checkBakeSettings(const BakeSettings& s) {
  if (s.faceSize < 1 || s.faceSize > 512) throw Error("bake face size must be within 1..512");
  if (s.raysPerTexel < 0 || s.raysPerTexel > 64)
    throw Error("bake rays per texel must be within 0..64");
  if (s.lightSamples < 1 || s.lightSamples > 65536)
    throw Error("bake light samples must be within 1..65536");
  if (s.bounceSkySamples < 0 || s.bounceSkySamples > 4096 || s.bounceLightSamples < 1 ||
      s.bounceLightSamples > 4096)
    throw Error("bake bounce samples must be within 0..4096 (sky) and 1..4096 (lights)");
}

// The probe at p, per column (bake.hpp's incidentRadiance for each).
std::vector<ProbeResult> incidentColumns(const RayScene& rays, const Scene& scene,
                                         const Columns& cols, const glm::dvec3& p, int order,
                                         const BakeSettings& settings,
                                         const RadianceVolume* indirect) {
  static thread_local std::pair<int, int> cachedKey{-1, -1};
  static thread_local TexelTable texels;
  if (cachedKey != std::pair<int, int>{settings.faceSize, order}) {
    texels = makeTexels(settings.faceSize, order);
    cachedKey = {settings.faceSize, order};
  }
  const int n = coeffCount(order), columns = cols.count();
  std::vector<ProbeResult> out(static_cast<std::size_t>(columns));
  for (ProbeResult& r : out) r.radiance = ShRgb(order);
  std::vector<double> lightVisibility(scene.sphericalLights.size(), 0.0);
  for (int li = 0; li < int(scene.sphericalLights.size()); ++li)
    if (directLightInProbes(scene, settings, li)) // else drawn per pixel by the renderer
      out[0].radiance += visibleSphereLight(rays, scene, li, p, order, settings.lightSamples,
                                            lightVisibility[std::size_t(li)]);
  std::vector<double> y(coeffCount(std::max(cols.maxOrder(), order)));
  Rng rng{seedOf(p, 0xB0B)};
  std::vector<double> acc(std::size_t(columns) * 3 * n, 0.0); // [column][coeff][rgb]
  const bool analytic = settings.analyticGradients;
  if (analytic && order > 5) throw Error("analytic gradients are available for orders 1..5");
  // [column][coeff][rgb] vectors
  std::vector<glm::dvec3> gradAcc(analytic ? std::size_t(columns) * 3 * n : 0, glm::dvec3(0.0));
  double yd[25];
  glm::dvec3 yg[25];
  std::size_t backFaces = 0;
  const std::size_t count = texels.dirs.size();
  const double maxDepth =
      settings.maxDepth > 0.0
          ? settings.maxDepth
          : 2.0 * std::max(1e-3, glm::length(settings.grid.boundsMax - settings.grid.boundsMin));
  // The analytic gradient of a surface seen at distance r goes as 1/r: a probe on a surface (grids
  // and level geometry on round coordinates) sees it at r = 0. Distances are clamped to a
  // thousandth of the probe spacing there, which keeps the gradient finite and leaves every ray
  // farther away as it was; the slope limiter then bounds it by the neighbours.
  const double minGradientDistance = [&] {
    const glm::dvec3 spacing = settings.grid.spacing();
    double smallest = glm::length(settings.grid.boundsMax - settings.grid.boundsMin);
    for (int a = 0; a < 3; ++a)
      if (spacing[a] > 0) smallest = std::min(smallest, spacing[a]);
    return 1e-3 * (smallest > 0 ? smallest : 1.0);
  }();
  double depthSum[6] = {}, depthSum2[6] = {};
  const std::size_t perFace = std::size_t(settings.faceSize) * settings.faceSize;
  // One ray per texel: the texel centre (the quadrature a GL capture renders), or raysPerTexel
  // uniformly jittered points, each weighed by the solid angle it stands for, (2/N)^2 / k times
  // the Jacobian (1 + s^2 + t^2)^(-3/2) of the face: unbiased, so silhouettes aligned with the
  // texel grid (walls, roof edges) no longer shift by up to half a texel.
  const int raysPerTexel = settings.raysPerTexel;
  std::vector<double> yRay(raysPerTexel > 0 ? n : 0);
  const double jitterArea =
      raysPerTexel > 0 ? 4.0 / (double(settings.faceSize) * settings.faceSize * raysPerTexel) : 0;
  const std::size_t rayCount = count * std::size_t(std::max(1, raysPerTexel));
  const double raySolidAngle = 4.0 * kPi / double(rayCount); // the footprint textures filter over
  const int strata = [&] {
    const int r = int(std::lround(std::sqrt(double(std::max(1, raysPerTexel)))));
    return r * r == raysPerTexel ? r : 0;
  }();
  ColumnRadiance L;
  for (std::size_t t = 0; t < count; ++t)
    for (int sub = 0; sub < std::max(1, raysPerTexel); ++sub) {
      glm::vec3 d;
      double omega;
      const float* wb = nullptr;
      if (raysPerTexel == 0) {
        d = texels.dirs[t];
        omega = texels.solidAngle[t];
        wb = texels.weightedBasis.data() + t * n;
      } else {
        const int face = int(t / perFace), j = int(t % perFace) / settings.faceSize,
                  i = int(t % perFace) % settings.faceSize;
        // Stratified when k is a square (a jittered sqrt(k) x sqrt(k) grid inside the texel).
        const double ox = strata > 0 ? (sub % strata + rng.uniform()) / strata : rng.uniform(),
                     oy = strata > 0 ? (sub / strata + rng.uniform()) / strata : rng.uniform();
        const double sc = 2.0 * (i + ox) / settings.faceSize - 1.0,
                     tc = 2.0 * (j + oy) / settings.faceSize - 1.0;
        const glm::dvec3 dd = glm::normalize(cubeFaceDirection(face, sc, tc));
        d = glm::vec3(dd);
        omega = jitterArea / std::pow(1.0 + sc * sc + tc * tc, 1.5);
        evalBasis(order, dd, yRay.data());
      }
      const RayScene::Hit h = rays.intersect(glm::vec3(p), d, kFar);
      {
        const double dist = h.hit ? std::min(double(h.distance), maxDepth) : maxDepth;
        depthSum[t / perFace] += dist;
        depthSum2[t / perFace] += dist * dist;
      }
      if (h.hit && h.backFace) {
        ++backFaces;
        continue;
      }
      // A light in front hides the sky or surface behind it; its own light is in the cap term.
      if (nearestLight(scene, p, glm::dvec3(d), h.hit ? double(h.distance) : kFar) >= 0) continue;
      zero(L.data(), columns);
      if (!h.hit) {
        cols.addDirectSky(settings.content, glm::dvec3(d), y.data(), L.data());
      } else {
        if (settings.surfaceEmission)
          L[0] = emissionAtHit(scene, h, glm::dvec3(d), raySolidAngle); // emitters: 0 bounces
        if (settings.bounces > 0)
          addBouncedRadiance(rays, scene, cols, settings, p, glm::dvec3(d), h, raySolidAngle, rng,
                             y.data(), indirect, L.data());
      }
      for (int c = 0; c < columns; ++c) {
        const glm::dvec3 Lc = L[std::size_t(c)];
        if (Lc == glm::dvec3(0.0)) continue;
        if (analytic && h.hit) {
          // -grad_p [y_i(w) c / r^2] L dA with dA = Omega r^2 / c, c = -n.w > 0 (see bake.hpp):
          //   = -(L Omega / r) grad y_i + (L Omega y_i / (c r)) (n + 3 c w)
          const glm::dvec3 w(d), nn(h.normal);
          const double r = std::max(double(h.distance), minGradientDistance),
                       cw = std::max(1e-6, -glm::dot(nn, w));
          evalBasisGradient(order, w, yd, yg);
          const glm::dvec3 radial = (nn + 3.0 * cw * w) / (cw * r);
          glm::dvec3* g = gradAcc.data() + std::size_t(c) * 3 * n;
          for (int k = 0; k < n; ++k) {
            const glm::dvec3 gk = omega * (-yg[k] / r + yd[k] * radial); // per unit radiance
            for (int ch = 0; ch < 3; ++ch) g[3 * k + ch] += Lc[ch] * gk;
          }
        }
        double* a = acc.data() + std::size_t(c) * 3 * n;
        if (wb) {
          for (int k = 0; k < n; ++k)
            for (int ch = 0; ch < 3; ++ch) a[3 * k + ch] += Lc[ch] * wb[k];
        } else {
          for (int k = 0; k < n; ++k)
            for (int ch = 0; ch < 3; ++ch) a[3 * k + ch] += Lc[ch] * yRay[k] * omega;
        }
      }
    }
  for (int c = 0; c < columns; ++c) {
    ProbeResult& r = out[std::size_t(c)];
    const double* a = acc.data() + std::size_t(c) * 3 * n;
    for (int k = 0; k < n; ++k)
      r.radiance.coeffs[k] += glm::dvec3(a[3 * k], a[3 * k + 1], a[3 * k + 2]);
    r.backFaceFraction = double(backFaces) / double(rayCount);
    const double raysPerFace = double(rayCount / 6);
    for (int f = 0; f < 6; ++f) {
      r.depth[2 * f] = float(depthSum[f] / raysPerFace);
      r.depth[2 * f + 1] = float(depthSum2[f] / raysPerFace);
    }
    if (analytic) {
      const glm::dvec3* g = gradAcc.data() + std::size_t(c) * 3 * n;
      for (int ax = 0; ax < 3; ++ax) r.gradient[ax] = ShRgb(order);
      for (int k = 0; k < n; ++k)
        for (int ax = 0; ax < 3; ++ax)
          r.gradient[ax].coeffs[k] = glm::dvec3(g[3 * k][ax], g[3 * k + 1][ax], g[3 * k + 2][ax]);
    }
  }
  if (analytic) {
    // A partly hidden light's gradient: the closed form scaled by its visible fraction (the
    // shadow boundary's own motion is ignored, as for surfaces).
    for (std::size_t li = 0; li < scene.sphericalLights.size(); ++li) {
      if (lightVisibility[li] <= 0.0) continue;
      const auto& l = scene.sphericalLights[li];
      auto g =
          sphereLightGradient(order, glm::dvec3(l.position), l.radius, p, glm::dvec3(l.radiance));
      for (int a = 0; a < 3; ++a) {
        g[a] *= lightVisibility[li];
        out[0].gradient[a] += g[a];
      }
    }
  }
  return out;
}

Columns radianceColumns(const Scene& scene) {
  Columns c;
  if (scene.environment.order > 0) {
    c.sky = bakeEnvironment(scene); // the scene file's sky at order 8, not only bands l < shOrder
    ShRgb direct = environmentDirectTerms(scene, c.sky.order);
    direct *= -1.0;
    c.skyWithoutDirectTerms = c.sky;
    c.skyWithoutDirectTerms += direct;
  }
  return c;
}

} // namespace

// Light `index`'s incident radiance SH at probe p with exact visibility to within the quadrature:
// the analytic cap (sphereLight) minus the share, y(w) L Omega/N, of every stratified cap
// direction w whose shadow ray is blocked. Unblocked lights stay exact; hidden ones vanish.
ShRgb visibleSphereLight(const RayScene& rays, const Scene& scene, int index, const glm::dvec3& p,
                         int order, int samples, double& visibleFraction, CapSamples* unblocked) {
  const SphericalLightSource& l = scene.sphericalLights[std::size_t(index)];
  visibleFraction = 1.0;
  if (unblocked) *unblocked = {};
  // A dark light (a transfer bake's sky columns) adds nothing: no shadow rays for it.
  if (l.radiance == glm::vec3(0.0f) && !unblocked) return ShRgb(order);
  ShRgb cap = sphereLight(order, glm::dvec3(l.position), l.radius, p, glm::dvec3(l.radiance));
  const CapSampler cs(p, l);
  if (cs.inside) return cap;
  std::vector<double> y(coeffCount(order));
  ShRgb blocked(order);
  int hidden = 0;
  const int n = samples;
  if (unblocked) unblocked->weight = cs.solidAngle / n;
  for (int i = 0; i < n; ++i) {
    const glm::dvec3 d = cs.fibonacci(i, n);
    if (reachesLight(rays, scene, p, d, index)) {
      if (unblocked) unblocked->directions.push_back(d);
      continue;
    }
    ++hidden;
    evalBasis(order, d, y.data());
    for (int k = 0; k < coeffCount(order); ++k) blocked.coeffs[k] += y[k] * glm::dvec3(l.radiance);
  }
  visibleFraction = 1.0 - double(hidden) / n;
  if (hidden == n) return ShRgb(order);
  blocked *= -cs.solidAngle / n;
  cap += blocked;
  return cap;
}

glm::dvec3 irradianceByRayCasting(const RayScene& rays, const Scene& scene, const glm::dvec3& x,
                                  const glm::dvec3& nIn, const BakeSettings& settings,
                                  int hemisphereSamples, int lightSamples) {
  checkBakeSettings(settings);
  const glm::dvec3 n = glm::normalize(nIn);
  glm::dvec3 t, b;
  basisAround(n, t, b);
  const glm::dvec3 origin = x + double(kRayEpsilon) * n;
  const ShRgb env = scene.environment.order > 0 ? bakeEnvironment(scene) : ShRgb();
  const Columns cols = radianceColumns(scene);
  std::vector<double> y(coeffCount(std::max(1, env.order)));
  Rng rng{seedOf(x, 0x5EED)};
  // Everything but the spherical lights: cosine-weighted stratified hemisphere rays (E = pi <L>);
  // rays that reach a light's sphere count zero here (the light hides what lies behind it), the
  // light samples below cover them.
  const int side = std::max(1, int(std::lround(std::sqrt(double(hemisphereSamples)))));
  glm::dvec3 sum(0.0);
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const double u1 = (i + 0.5) / side, u2 = (j + 0.5) / side;
      const double r = std::sqrt(u1), phi = 2.0 * kPi * u2;
      const glm::dvec3 d =
          r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0, 1.0 - u1)) * n;
      const RayScene::Hit h = rays.intersect(glm::vec3(origin), glm::vec3(d), kFar);
      if (nearestLight(scene, origin, d, h.hit ? double(h.distance) : kFar) >= 0) continue;
      if (!h.hit) {
        if (env.order > 0) {
          evalBasis(env.order, d, y.data());
          for (int k = 0; k < coeffCount(env.order); ++k) sum += y[k] * env.coeffs[k];
        }
      } else if (!h.backFace) {
        sum += emissionAtHit(scene, h, d, 2.0 * kPi / double(side * side));
        if (settings.bounces > 0)
          addBouncedRadiance(rays, scene, cols, settings, origin, d, h,
                             2.0 * kPi / double(side * side), rng, y.data(), nullptr, &sum);
      }
    }
  glm::dvec3 e = kPi * sum / double(side * side);
  // Spherical lights: stratified directions in each light's cone, each with its own shadow ray,
  // so partial occlusion and the horizon are exact in the limit.
  const int ls = std::max(1, int(std::lround(std::sqrt(double(lightSamples)))));
  for (int li = 0; li < int(scene.sphericalLights.size()); ++li) {
    const SphericalLightSource& l = scene.sphericalLights[std::size_t(li)];
    const CapSampler cs(origin, l);
    if (cs.inside) continue; // inside a light: not a surface we shade
    double acc = 0.0;
    for (int i = 0; i < ls; ++i)
      for (int j = 0; j < ls; ++j) {
        const glm::dvec3 d = cs.direction(i, j, ls, 0.5, 0.5);
        const double c = glm::dot(d, n);
        if (c > 0 && reachesLight(rays, scene, origin, d, li)) acc += c;
      }
    e += glm::dvec3(l.radiance) * (cs.solidAngle * acc / double(ls * ls));
  }
  return e;
}

ProbeResult incidentRadiance(const RayScene& rays, const Scene& scene, const glm::dvec3& p,
                             int order, const BakeSettings& settings) {
  checkOrder(order);
  checkBakeSettings(settings);
  if (settings.bounces < 0 || settings.bounces > 1) throw Error("bake supports 0 or 1 bounces");
  return std::move(
      incidentColumns(rays, scene, radianceColumns(scene), p, order, settings, settings.indirect)
          .front());
}

namespace {

// One pass over probes [begin, end): a volume per column.
std::vector<RadianceVolume>
bakePass(const Scene& scene, const Columns& cols, const BakeSettings& settings,
         const RadianceVolume* indirect, std::size_t begin, std::size_t end,
         const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<RadianceVolume> v(std::size_t(cols.count()), RadianceVolume(settings.grid, true));
  v[0].depth.assign(settings.grid.probeCount() * 12, 0.0f);
  end = std::min(end, settings.grid.probeCount());
  if (begin > end) throw Error("bad probe range");
  const RayScene rays(scene);
  std::atomic<std::size_t> done{0};
  std::atomic<bool> finished{false};
  std::thread reporter;
  if (progress)
    reporter = std::thread([&] {
      while (!finished.load()) {
        progress(done.load(), end - begin);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    });
  const int order = settings.grid.order;
  try {
    detail::parallelFor(begin, end, [&](std::size_t p) {
      const glm::dvec3 pos = settings.grid.probePosition(p);
      const std::vector<ProbeResult> r =
          incidentColumns(rays, scene, cols, pos, order, settings, indirect);
      for (std::size_t c = 0; c < v.size(); ++c) {
        v[c].setProbe(p, r[c].radiance);
        if (settings.analyticGradients)
          for (int axis = 0; axis < 3; ++axis) v[c].setGradient(p, axis, r[c].gradient[axis]);
      }
      v[0].valid[p] = r[0].backFaceFraction > settings.invalidBackFaceFraction ? 0 : 1;
      std::copy(r[0].depth.begin(), r[0].depth.end(), v[0].depth.begin() + std::ptrdiff_t(p * 12));
      if (settings.gradientsFromCaptures) {
        for (int axis = 0; axis < 3; ++axis) {
          glm::dvec3 h(0.0);
          h[axis] = settings.captureStep;
          const std::vector<ProbeResult> plus =
              incidentColumns(rays, scene, cols, pos + h, order, settings, indirect);
          const std::vector<ProbeResult> minus =
              incidentColumns(rays, scene, cols, pos - h, order, settings, indirect);
          for (std::size_t c = 0; c < v.size(); ++c) {
            ShRgb d = plus[c].radiance, m = minus[c].radiance;
            m *= -1.0;
            d += m;
            d *= 1.0 / (2.0 * settings.captureStep);
            v[c].setGradient(p, axis, d);
          }
        }
      }
      ++done;
    });
  } catch (...) {
    finished = true;
    if (reporter.joinable()) reporter.join();
    throw;
  }
  finished = true;
  if (reporter.joinable()) reporter.join();
  if (progress) progress(end - begin, end - begin);
  for (std::size_t c = 1; c < v.size(); ++c) {
    v[c].valid = v[0].valid;
    v[c].depth = v[0].depth;
  }
  return v;
}

// Every pass of a bake with `settings.bounces`, per column.
std::vector<RadianceVolume>
bakeAllPasses(const Scene& scene, const Columns& cols, const BakeSettings& settings,
              std::size_t begin, std::size_t end,
              const std::function<void(std::size_t, std::size_t)>& progress) {
  if (settings.bounces < 0 || settings.bounces > 16) throw Error("bake supports 0 to 16 bounces");
  checkBakeSettings(settings);
  checkPerPixelLights(scene, settings);
  if (settings.bounces <= 1)
    return bakePass(scene, cols, settings, settings.indirect, begin, end, progress);
  // Multi-bounce: emitters and sky alone (pass 0), then passes 1..N, each lighting surfaces with
  // the previous pass's surface part. Every pass covers the whole grid: hit points anywhere in the
  // box look it up, whatever probe range this call returns.
  const std::size_t all = settings.grid.probeCount();
  const int passes = settings.bounces + 1;
  int pass = 0;
  std::function<void(std::size_t, std::size_t)> passProgress;
  if (progress) // an empty one starts no reporter thread (each waited up to 200 ms to stop)
    passProgress = [&](std::size_t done, std::size_t count) {
      progress(std::size_t(pass) * count + done, std::size_t(passes) * count);
    };
  BakeSettings plain = settings;
  plain.gradientsFromCaptures = plain.analyticGradients = false;
  plain.content = VolumeContent::Everything; // the surface part is what these passes are for
  plain.indirect = nullptr;
  BakeSettings skyAndLights = plain;
  skyAndLights.bounces = 0;
  skyAndLights.surfaceEmission = false; // emissive surfaces belong to the surface part
  const std::vector<RadianceVolume> direct =
      bakePass(scene, cols, skyAndLights, nullptr, 0, all, passProgress);
  std::vector<RadianceVolume> surfaces(direct.size(), RadianceVolume(settings.grid, false)),
      previous;
  for (pass = 1; pass < passes; ++pass) {
    const bool last = pass == passes - 1;
    BakeSettings s = last ? settings : plain;
    s.bounces = 1;
    s.indirect = nullptr;
    const RadianceVolume* indirect = pass > 1 ? surfaces.data() : nullptr;
    previous = last ? bakePass(scene, cols, s, indirect, begin, end, passProgress)
                    : bakePass(scene, cols, s, indirect, 0, all, passProgress);
    if (last) break;
    for (std::size_t c = 0; c < surfaces.size(); ++c) {
      for (std::size_t i = 0; i < surfaces[c].coeffs.size(); ++i)
        surfaces[c].coeffs[i] = previous[c].coeffs[i] - direct[c].coeffs[i];
      surfaces[c].valid = previous[0].valid;
      surfaces[c].depth = previous[0].depth; // hit-point lookups leak-aware too
    }
  }
  return previous;
}

} // namespace

RadianceVolume bakeVolume(const Scene& scene, const BakeSettings& settings, std::size_t begin,
                          std::size_t end,
                          const std::function<void(std::size_t, std::size_t)>& progress) {
  RadianceVolume v = std::move(
      bakeAllPasses(scene, radianceColumns(scene), settings, begin, end, progress).front());
  v.bake = bakeRecord(scene, settings);
  return v;
}

BakeRecord bakeRecord(const Scene& scene, const BakeSettings& settings) {
  BakeRecord r;
  r.faceSize = std::uint32_t(settings.faceSize);
  r.raysPerTexel = std::uint32_t(settings.raysPerTexel);
  r.bounces = std::uint32_t(settings.bounces);
  r.lightSamples = std::uint32_t(settings.lightSamples);
  r.bounceSkySamples = std::uint32_t(settings.bounceSkySamples);
  r.bounceLightSamples = std::uint32_t(settings.bounceLightSamples);
  r.gradients = settings.analyticGradients       ? GradientSource::Analytic
                : settings.gradientsFromCaptures ? GradientSource::Captures
                                                 : GradientSource::None;
  r.sceneHash = contentHash(scene);
  r.content = settings.content;
  for (int li = 0; li < int(scene.sphericalLights.size()) && li < 32; ++li)
    if (!directLightInProbes(scene, settings, li)) r.perPixelLights |= 1u << li;
  return r;
}

TransferVolume bakeTransferVolume(const Scene& scene, const BakeSettings& settings, int skyOrder,
                                  const std::function<void(std::size_t, std::size_t)>& progress) {
  return bakeTransferVolume(scene, settings, skyOrder, 0, settings.grid.probeCount(), progress);
}

TransferVolume bakeTransferVolume(const Scene& scene, const BakeSettings& settings, int skyOrder,
                                  std::size_t begin, std::size_t end,
                                  const std::function<void(std::size_t, std::size_t)>& progress) {
  checkOrder(skyOrder);
  if (skyOrder > 8) throw Error("transfer bakes take sky orders 1..8");
  // Contents other than everything: column 0 leaves the lights' direct light out as a radiance
  // bake does, and for indirect-only the sky columns leave the sky's direct light out too (the
  // relight's sky, a folded sun included, is "the sky": transfer volumes have no disc terms apart).
  checkGrid(settings.grid);
  checkBakeSettings(settings);
  checkPerPixelLights(scene, settings);
  // Column 0 is the scene without its sky; the record names that scene, since the sky is the
  // relight's input.
  Scene withoutSky = scene;
  withoutSky.environment = ShRgb();
  Columns cols;
  cols.skyBasisOrder = skyOrder;
  const std::size_t all = settings.grid.probeCount();
  end = std::min(end, all);
  if (begin > end) throw Error("bad probe range");
  const std::vector<RadianceVolume> v =
      bakeAllPasses(withoutSky, cols, settings, begin, end, progress);
  TransferVolume t;
  t.grid = settings.grid;
  t.skyOrder = skyOrder;
  t.hasGradients = settings.analyticGradients || settings.gradientsFromCaptures;
  const std::size_t rows = t.rowsPerProbe(), radianceRows = rows / (t.hasGradients ? 4 : 1),
                    skyN = t.skyCoeffs();
  t.constant.assign(all * rows, 0.0f);
  t.transfer.assign(all * skyN * rows, 0.0f);
  auto store = [&](const RadianceVolume& column, float* dst, std::size_t stride) {
    for (std::size_t p = 0; p < all; ++p) {
      float* row = dst + p * stride;
      std::copy_n(column.coeffs.begin() + std::ptrdiff_t(p * radianceRows), radianceRows, row);
      if (t.hasGradients)
        std::copy_n(column.gradients.begin() + std::ptrdiff_t(p * 3 * radianceRows),
                    3 * radianceRows, row + radianceRows);
    }
  };
  store(v[0], t.constant.data(), rows);
  for (std::size_t j = 0; j < skyN; ++j) store(v[1 + j], t.transfer.data() + j * rows, skyN * rows);
  t.valid = v[0].valid;
  t.depth = v[0].depth;
  t.bake = bakeRecord(withoutSky, settings);
  return t;
}

} // namespace prtlight::bake
