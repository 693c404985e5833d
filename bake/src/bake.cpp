#include <prtlight/bake/bake.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/gpu/shading.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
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
};

RayScene::RayScene(const Scene& s) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("Embree: cannot create a device");
  impl_->scene = rtcNewScene(impl_->device);
  for (const Mesh& m : s.meshes) {
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.positions.size()));
    for (std::size_t i = 0; i < m.positions.size(); ++i)
      v[3 * i] = m.positions[i].x, v[3 * i + 1] = m.positions[i].y, v[3 * i + 2] = m.positions[i].z;
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.indices.size() / 3));
    std::copy(m.indices.begin(), m.indices.end(), idx);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
    if (impl_->materialOfGeometry.size() <= id) impl_->materialOfGeometry.resize(id + 1, 0);
    impl_->materialOfGeometry[id] = m.material;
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
  h.backFace = glm::dot(n, d) > 0.0f;
  h.normal = h.backFace ? -n : n;
  h.material = impl_->materialOfGeometry[rh.hit.geomID];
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

bool lightVisible(const RayScene& rays, const glm::dvec3& p, const SphericalLightSource& l) {
  const glm::dvec3 toC = glm::dvec3(l.position) - p;
  const double dist = glm::length(toC);
  if (dist <= l.radius) return true; // inside the light
  return !rays.occluded(glm::vec3(p), glm::vec3(toC / dist), float(dist - l.radius));
}

// Radiance leaving a front-face hit towards the ray origin at 1 bounce: albedo/pi times the
// direct irradiance there (environment unshadowed, spherical lights if their centre is visible).
glm::dvec3 bouncedRadiance(const RayScene& rays, const Scene& scene, const ShadingBlocks& blocks,
                           int shadeOrder, const glm::vec3& origin, const glm::vec3& d,
                           const RayScene::Hit& h, const RadianceVolume* indirect = nullptr) {
  const glm::vec3 x = origin + h.distance * d + kRayEpsilon * h.normal;
  glm::vec3 e = shadeEnvironment(shadeOrder, blocks.environment, h.normal);
  if (indirect)
    e += glm::vec3(evalIrradiance(lookup(*indirect, glm::dvec3(x)), glm::dvec3(h.normal)));
  for (const auto& l : scene.sphericalLights) {
    if (!lightVisible(rays, glm::dvec3(x), l)) continue;
    const Std140SphericalLight sl{{l.position.x, l.position.y, l.position.z, l.radius},
                                  {l.radiance.x, l.radiance.y, l.radiance.z, 0}};
    e += shadeSphericalLight(shadeOrder, sl, x, h.normal);
  }
  return glm::dvec3(scene.materials[h.material].albedo * e / std::numbers::pi_v<float>);
}

// The environment block that lights surfaces at a bounce (spherical lights are shaded one by one,
// with their shadow ray); empty at 0 bounces.
ShadingBlocks bounceBlocks(const Scene& scene, const BakeSettings& settings, int shadeOrder) {
  if (settings.bounces <= 0) return {};
  Scene lightsOnly;
  lightsOnly.shOrder = shadeOrder;
  lightsOnly.environment = scene.environment;
  return makeShadingBlocks(lightsOnly);
}

// An orthonormal frame around n (Duff et al. 2017).
void basisAround(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
  const double sign = std::copysign(1.0, n.z), a = -1.0 / (sign + n.z), c = n.x * n.y * a;
  t = {1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

} // namespace

glm::dvec3 irradianceByRayCasting(const RayScene& rays, const Scene& scene, const glm::dvec3& x,
                                  const glm::dvec3& nIn, const BakeSettings& settings,
                                  int hemisphereSamples, int lightSamples) {
  const glm::dvec3 n = glm::normalize(nIn);
  glm::dvec3 t, b;
  basisAround(n, t, b);
  const glm::dvec3 origin = x + double(kRayEpsilon) * n;
  const int shadeOrder = std::clamp(scene.shOrder, 2, 5);
  const ShadingBlocks blocks = bounceBlocks(scene, settings, shadeOrder);
  const bool hasEnv = scene.environment.order > 0;
  const ShRgb env =
      hasEnv ? toConvention(scene.environment, ShConvention::CondonShortley) : ShRgb(1);
  std::vector<double> y(coeffCount(env.order));
  // Everything but the spherical lights: cosine-weighted stratified hemisphere rays (E = pi <L>);
  // rays that reach a light's sphere count zero here, the light samples below cover them.
  const int side = std::max(1, int(std::lround(std::sqrt(double(hemisphereSamples)))));
  glm::dvec3 sum(0.0);
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const double u1 = (i + 0.5) / side, u2 = (j + 0.5) / side;
      const double r = std::sqrt(u1), phi = 2.0 * std::numbers::pi * u2;
      const glm::dvec3 d =
          r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0, 1.0 - u1)) * n;
      const RayScene::Hit h = rays.intersect(glm::vec3(origin), glm::vec3(d), kFar);
      bool toLight = false;
      for (const auto& l : scene.sphericalLights) {
        const glm::dvec3 oc = glm::dvec3(l.position) - origin;
        const double tc = glm::dot(oc, d), d2 = glm::dot(oc, oc) - tc * tc;
        if (tc > 0 && d2 < double(l.radius) * l.radius && (!h.hit || tc < h.distance))
          toLight = true;
      }
      if (toLight) continue;
      if (!h.hit) {
        if (hasEnv) {
          evalBasis(env.order, d, y.data());
          for (int k = 0; k < coeffCount(env.order); ++k) sum += y[k] * env.coeffs[k];
        }
      } else if (!h.backFace) {
        sum += glm::dvec3(scene.materials[h.material].emission);
        if (settings.bounces > 0)
          sum +=
              bouncedRadiance(rays, scene, blocks, shadeOrder, glm::vec3(origin), glm::vec3(d), h);
      }
    }
  glm::dvec3 e = std::numbers::pi * sum / double(side * side);
  // Spherical lights: uniform directions in each light's cone, each with its own shadow ray, so
  // partial occlusion and the horizon are exact in the limit.
  for (const auto& l : scene.sphericalLights) {
    const glm::dvec3 oc = glm::dvec3(l.position) - origin;
    const double dist = glm::length(oc);
    if (dist <= l.radius) continue; // inside a light: not a surface we shade
    const glm::dvec3 axis = oc / dist;
    const double cosMax =
        std::sqrt(std::max(0.0, 1.0 - double(l.radius) * l.radius / (dist * dist)));
    const double cone = 2.0 * std::numbers::pi * (1.0 - cosMax);
    glm::dvec3 lt, lb;
    basisAround(axis, lt, lb);
    const int ls = std::max(1, int(std::lround(std::sqrt(double(lightSamples)))));
    double acc = 0.0;
    for (int i = 0; i < ls; ++i)
      for (int j = 0; j < ls; ++j) {
        const double cosT = 1.0 - (i + 0.5) / ls * (1.0 - cosMax);
        const double sinT = std::sqrt(std::max(0.0, 1.0 - cosT * cosT));
        const double phi = 2.0 * std::numbers::pi * (j + 0.5) / ls;
        const glm::dvec3 d = sinT * std::cos(phi) * lt + sinT * std::sin(phi) * lb + cosT * axis;
        const double c = glm::dot(d, n);
        if (c <= 0) continue;
        // Distance to the sphere along d.
        const double tc = glm::dot(oc, d);
        const double th =
            std::sqrt(std::max(0.0, double(l.radius) * l.radius - (dist * dist - tc * tc)));
        if (!rays.occluded(glm::vec3(origin), glm::vec3(d), float(tc - th))) acc += c;
      }
    e += glm::dvec3(l.radiance) * (cone * acc / double(ls * ls));
  }
  return e;
}

ProbeResult incidentRadiance(const RayScene& rays, const Scene& scene, const glm::dvec3& p,
                             int order, const BakeSettings& settings) {
  checkOrder(order);
  if (settings.bounces < 0 || settings.bounces > 1) throw Error("bake supports 0 or 1 bounces");
  if (settings.faceSize < 1 || settings.faceSize > 512)
    throw Error("bake face size must be within 1..512");
  static thread_local std::pair<int, int> cachedKey{-1, -1};
  static thread_local TexelTable texels;
  if (cachedKey != std::pair<int, int>{settings.faceSize, order}) {
    texels = makeTexels(settings.faceSize, order);
    cachedKey = {settings.faceSize, order};
  }
  const int n = coeffCount(order);
  ProbeResult out;
  out.radiance = ShRgb(order);
  for (const auto& l : scene.sphericalLights)
    if (lightVisible(rays, p, l))
      out.radiance +=
          sphereLight(order, glm::dvec3(l.position), l.radius, p, glm::dvec3(l.radiance));
  const bool hasEnv = scene.environment.order > 0;
  const ShRgb env =
      hasEnv ? toConvention(scene.environment, ShConvention::CondonShortley) : ShRgb(1);
  std::vector<double> y(coeffCount(std::max(1, env.order)));
  // Direct light at hit points (1 bounce): the environment block and every spherical light.
  const int shadeOrder = std::clamp(scene.shOrder, 2, 5);
  const ShadingBlocks blocks = bounceBlocks(scene, settings, shadeOrder);
  std::vector<double> acc(3 * n, 0.0);
  const bool analytic = settings.analyticGradients;
  if (analytic && order > 5) throw Error("analytic gradients are available for orders 1..5");
  std::vector<glm::dvec3> gradAcc(analytic ? 3 * n : 0, glm::dvec3(0.0)); // [coeff][rgb] vectors
  double yd[25];
  glm::dvec3 yg[25];
  std::size_t backFaces = 0;
  const std::size_t count = texels.dirs.size();
  const double maxDepth =
      settings.maxDepth > 0.0
          ? settings.maxDepth
          : 2.0 * std::max(1e-3, glm::length(settings.grid.boundsMax - settings.grid.boundsMin));
  double depthSum[6] = {}, depthSum2[6] = {};
  const std::size_t perFace = std::size_t(settings.faceSize) * settings.faceSize;
  for (std::size_t t = 0; t < count; ++t) {
    const glm::vec3 d = texels.dirs[t];
    const RayScene::Hit h = rays.intersect(glm::vec3(p), d, kFar);
    {
      const double dist = h.hit ? std::min(double(h.distance), maxDepth) : maxDepth;
      depthSum[t / perFace] += dist;
      depthSum2[t / perFace] += dist * dist;
    }
    glm::dvec3 L(0.0);
    if (!h.hit) {
      if (hasEnv) {
        evalBasis(env.order, glm::dvec3(d), y.data());
        for (int k = 0; k < coeffCount(env.order); ++k) L += y[k] * env.coeffs[k];
      }
    } else if (h.backFace) {
      ++backFaces;
    } else {
      if (settings.surfaceEmission)
        L = glm::dvec3(scene.materials[h.material].emission); // emitters count at 0 bounces too
      if (settings.bounces > 0)
        L +=
            bouncedRadiance(rays, scene, blocks, shadeOrder, glm::vec3(p), d, h, settings.indirect);
    }
    if (L == glm::dvec3(0.0)) continue;
    if (analytic && h.hit) {
      // -grad_p [y_i(w) c / r^2] L dA with dA = Omega r^2 / c, c = -n.w > 0 (see bake.hpp):
      //   = -(L Omega / r) grad y_i + (L Omega y_i / (c r)) (n + 3 c w)
      const glm::dvec3 w(d), nn(h.normal);
      const double r = h.distance, c = std::max(1e-6, -glm::dot(nn, w));
      const double omega = texels.solidAngle[t];
      evalBasisGradient(order, w, yd, yg);
      const glm::dvec3 radial = (nn + 3.0 * c * w) / (c * r);
      for (int k = 0; k < n; ++k) {
        const glm::dvec3 gk = omega * (-yg[k] / r + yd[k] * radial); // per unit radiance
        for (int ch = 0; ch < 3; ++ch) gradAcc[3 * k + ch] += L[ch] * gk;
      }
    }
    const float* wb = texels.weightedBasis.data() + t * n;
    for (int k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) acc[3 * k + c] += L[c] * wb[k];
  }
  for (int k = 0; k < n; ++k)
    out.radiance.coeffs[k] += glm::dvec3(acc[3 * k], acc[3 * k + 1], acc[3 * k + 2]);
  out.backFaceFraction = double(backFaces) / double(count);
  for (int f = 0; f < 6; ++f) {
    out.depth[2 * f] = float(depthSum[f] / double(perFace));
    out.depth[2 * f + 1] = float(depthSum2[f] / double(perFace));
  }
  if (analytic) {
    for (int a = 0; a < 3; ++a) out.gradient[a] = ShRgb(order);
    for (int k = 0; k < n; ++k)
      for (int a = 0; a < 3; ++a)
        out.gradient[a].coeffs[k] =
            glm::dvec3(gradAcc[3 * k][a], gradAcc[3 * k + 1][a], gradAcc[3 * k + 2][a]);
    for (const auto& l : scene.sphericalLights)
      if (lightVisible(rays, p, l)) {
        const auto g =
            sphereLightGradient(order, glm::dvec3(l.position), l.radius, p, glm::dvec3(l.radiance));
        for (int a = 0; a < 3; ++a) out.gradient[a] += g[a];
      }
  }
  return out;
}

namespace {

RadianceVolume bakePass(const Scene& scene, const BakeSettings& settings, std::size_t begin,
                        std::size_t end,
                        const std::function<void(std::size_t, std::size_t)>& progress) {
  RadianceVolume v(settings.grid, true);
  v.depth.assign(settings.grid.probeCount() * 12, 0.0f);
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
  try {
    detail::parallelFor(begin, end, [&](std::size_t p) {
      const ProbeResult r = incidentRadiance(rays, scene, settings.grid.probePosition(p),
                                             settings.grid.order, settings);
      v.setProbe(p, r.radiance);
      v.valid[p] = r.backFaceFraction > settings.invalidBackFaceFraction ? 0 : 1;
      std::copy(r.depth.begin(), r.depth.end(), v.depth.begin() + std::ptrdiff_t(p * 12));
      if (settings.analyticGradients)
        for (int axis = 0; axis < 3; ++axis) v.setGradient(p, axis, r.gradient[axis]);
      if (settings.gradientsFromCaptures) {
        const glm::dvec3 pos = settings.grid.probePosition(p);
        for (int axis = 0; axis < 3; ++axis) {
          glm::dvec3 h(0.0);
          h[axis] = settings.captureStep;
          ShRgb d = incidentRadiance(rays, scene, pos + h, settings.grid.order, settings).radiance;
          ShRgb minus =
              incidentRadiance(rays, scene, pos - h, settings.grid.order, settings).radiance;
          minus *= -1.0;
          d += minus;
          d *= 1.0 / (2.0 * settings.captureStep);
          v.setGradient(p, axis, d);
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
  return v;
}

} // namespace

RadianceVolume bakeVolume(const Scene& scene, const BakeSettings& settings, std::size_t begin,
                          std::size_t end,
                          const std::function<void(std::size_t, std::size_t)>& progress) {
  if (settings.bounces < 0 || settings.bounces > 16) throw Error("bake supports 0 to 16 bounces");
  if (settings.bounces <= 1) return bakePass(scene, settings, begin, end, progress);
  // Multi-bounce: emitters and sky alone (pass 0), then passes 1..N, each lighting surfaces with
  // the previous pass's surface part. Every pass covers the whole grid: hit points anywhere in the
  // box look it up, whatever probe range this call returns.
  const std::size_t all = settings.grid.probeCount();
  const int passes = settings.bounces + 1;
  int pass = 0;
  auto passProgress = [&](std::size_t done, std::size_t count) {
    if (progress) progress(std::size_t(pass) * count + done, std::size_t(passes) * count);
  };
  BakeSettings plain = settings;
  plain.gradientsFromCaptures = plain.analyticGradients = false;
  plain.indirect = nullptr;
  BakeSettings skyAndLights = plain;
  skyAndLights.bounces = 0;
  skyAndLights.surfaceEmission = false; // emissive surfaces belong to the surface part
  const RadianceVolume direct = bakePass(scene, skyAndLights, 0, all, passProgress);
  RadianceVolume surfaces(settings.grid, false), previous;
  for (pass = 1; pass < passes; ++pass) {
    const bool last = pass == passes - 1;
    BakeSettings s = last ? settings : plain;
    s.bounces = 1;
    s.indirect = pass > 1 ? &surfaces : nullptr;
    previous = last ? bakePass(scene, s, begin, end, passProgress)
                    : bakePass(scene, s, 0, all, passProgress);
    if (last) break;
    for (std::size_t i = 0; i < surfaces.coeffs.size(); ++i)
      surfaces.coeffs[i] = previous.coeffs[i] - direct.coeffs[i];
    surfaces.valid = previous.valid;
    surfaces.depth = previous.depth; // hit-point lookups leak-aware too
  }
  return previous;
}

} // namespace prtlight::bake
