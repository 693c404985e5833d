#include <prtlight/reference/renderer.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "core/internal/parallel_for.hpp"

namespace prtlight::reference {

namespace {

constexpr double kPi = std::numbers::pi;

// splitmix64: tiny, fast, and good enough for 53-bit uniforms; one stream per pixel and sample.
struct Rng {
  std::uint64_t state;
  std::uint64_t nextBits() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(nextBits() >> 11) * 0x1.0p-53; }
};

std::uint64_t streamSeed(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  Rng r{seed * 0x9e3779b97f4a7c15ull ^ (a + 0x632be59bd9b4e019ull)};
  r.nextBits();
  r.state ^= b * 0xd1b54a32d192ed03ull;
  return r.nextBits();
}

// An orthonormal frame around a unit vector (Duff et al. 2017).
void frame(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
  const double s = std::copysign(1.0, n.z);
  const double a = -1.0 / (s + n.z);
  const double c = n.x * n.y * a;
  t = {1.0 + s * n.x * n.x * a, s * c, -s * n.x};
  b = {c, s + n.y * n.y * a, -n.y};
}

glm::dvec3 around(const glm::dvec3& axis, double cosTheta, double phi) {
  glm::dvec3 t, b;
  frame(axis, t, b);
  const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
  return sinTheta * std::cos(phi) * t + sinTheta * std::sin(phi) * b + cosTheta * axis;
}

double luminance(const glm::dvec3& c) {
  return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

// Lat-long addressing, written here from docs/conventions.md rather than taken from lighting/:
// row 0 is +Y, theta = pi (row + 1/2) / H at centres, phi = 2 pi (u - 1/2),
// d = (sin theta cos phi, cos theta, sin theta sin phi).
struct LatLongTexel {
  int column, row;
};
LatLongTexel latLongTexelOf(const glm::dvec3& d, int width, int height) {
  const double theta = std::acos(std::clamp(d.y, -1.0, 1.0));
  double u = std::atan2(d.z, d.x) / (2.0 * kPi) + 0.5;
  u -= std::floor(u);
  return {std::min(width - 1, int(u * width)), std::min(height - 1, int(theta / kPi * height))};
}
glm::dvec3 latLongValue(const Image& map, const glm::dvec3& d) {
  const LatLongTexel t = latLongTexelOf(d, map.width, map.height);
  const float* px = map.pixel(t.column, t.row);
  return {px[0], px[1], px[2]};
}

// Cube addressing from the GL spec's major-axis table (GL 4.5, 8.13): face, then s = sc / |ma|
// and t = tc / |ma| in [-1, 1], and the texel (column from s, row from t).
struct CubeTexel {
  int face, column, row;
  double s, t;
};
CubeTexel cubeTexelOf(const glm::dvec3& d, int size) {
  const glm::dvec3 a = glm::abs(d);
  int face;
  double sc, tc, ma;
  if (a.x >= a.y && a.x >= a.z) {
    face = d.x > 0 ? 0 : 1, ma = a.x, sc = d.x > 0 ? -d.z : d.z, tc = -d.y;
  } else if (a.y >= a.z) {
    face = d.y > 0 ? 2 : 3, ma = a.y, sc = d.x, tc = d.y > 0 ? d.z : -d.z;
  } else {
    face = d.z > 0 ? 4 : 5, ma = a.z, sc = d.z > 0 ? d.x : -d.x, tc = -d.y;
  }
  const double s = sc / ma, t = tc / ma;
  return {face, std::clamp(int((s + 1.0) * 0.5 * size), 0, size - 1),
          std::clamp(int((t + 1.0) * 0.5 * size), 0, size - 1), s, t};
}
// The same table read backwards: the (unnormalised) direction through (s, t) of a face.
glm::dvec3 cubeDirection(int face, double s, double t) {
  switch (face) {
  case 0:
    return {1.0, -t, -s};
  case 1:
    return {-1.0, -t, s};
  case 2:
    return {s, 1.0, t};
  case 3:
    return {s, -1.0, -t};
  case 4:
    return {s, -t, 1.0};
  default:
    return {-s, -t, -1.0};
  }
}
glm::dvec3 cubeValue(const CubeMap& cube, const glm::dvec3& d) {
  const CubeTexel t = cubeTexelOf(d, cube.size);
  const float* px = cube.faces[t.face].pixel(t.column, t.row);
  return {px[0], px[1], px[2]};
}
// Solid angle of the face rectangle [s0, s1] x [t0, t1] on the unit cube: the area element
// ds dt / (1 + s^2 + t^2)^(3/2) integrates to atan(s t / sqrt(1 + s^2 + t^2)) at the corners.
double cubeSolidAngle(double s0, double s1, double t0, double t1) {
  auto corner = [](double s, double t) { return std::atan2(s * t, std::sqrt(1 + s * s + t * t)); };
  return corner(s1, t1) - corner(s0, t1) - corner(s1, t0) + corner(s0, t0);
}

// Legendre P_l(x) by Bonnet's recurrence.
double legendre(int l, double x) {
  double p0 = 1.0, p1 = x;
  if (l == 0) return p0;
  for (int k = 2; k <= l; ++k) {
    const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

// A_l = 2 pi int_0^1 x P_l(x) dx: pi, 2pi/3, 0 for odd l > 1, and for even l >= 2
// 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2) (Ramamoorthi & Hanrahan 2001).
double clampedCosineCoefficient(int l) {
  if (l == 0) return kPi;
  if (l == 1) return 2.0 * kPi / 3.0;
  if (l % 2) return 0.0;
  double binomial = 1.0; // l! / (2^l ((l/2)!)^2), built as a product to stay in range
  for (int k = 1; k <= l / 2; ++k) binomial *= double(l / 2 + k) / double(4 * k);
  const double sign = (l / 2 - 1) % 2 ? -1.0 : 1.0;
  return 2.0 * kPi * sign / ((l + 2.0) * (l - 1.0)) * binomial;
}

// Real SH radiance of a coefficient set at d, with the coefficients' own sign convention undone
// here: the general basis (sh/), not the unrolled bands the SH renderers evaluate.
glm::dvec3 shRadiance(const ShRgb& c, const glm::dvec3& d) {
  thread_local std::vector<double> y; // grows once per thread: no allocation per sample
  if (y.size() < c.coeffs.size()) y.resize(c.coeffs.size());
  evalBasis(c.order, d, y.data());
  glm::dvec3 sum(0.0);
  for (int l = 0; l < c.order; ++l)
    for (int m = -l; m <= l; ++m) {
      const int i = l * (l + 1) + m;
      const double s = c.convention == ShConvention::NoCondonShortley && (std::abs(m) % 2) ? -1 : 1;
      sum += s * y[i] * c.coeffs[i];
    }
  return sum;
}

// A discrete distribution over a map's texels, as rows of columns: a row by its total weight,
// then a column in it. Weights are luminance x texel solid angle.
class TexelTable {
public:
  TexelTable(int rows, int columns)
      : rows_(rows), columns_(columns), rowCdf_(std::size_t(rows) + 1, 0.0),
        columnCdf_(std::size_t(rows) * (columns + 1), 0.0) {}
  void set(int row, int column, double weight) {
    double* cdf = columnsOf(row);
    cdf[column + 1] = cdf[column] + (std::isfinite(weight) && weight > 0 ? weight : 0.0);
    if (column == columns_ - 1) rowCdf_[row + 1] = rowCdf_[row] + cdf[columns_];
  }
  double total() const { return rowCdf_[rows_]; }
  void pick(Rng& rng, int& row, int& column) const {
    row = pickFrom(rowCdf_.data(), rows_, rng.uniform() * total());
    const double* cdf = columnsOf(row);
    column = pickFrom(cdf, columns_, rng.uniform() * cdf[columns_]);
  }
  double probability(int row, int column) const {
    const double* cdf = columnsOf(row);
    return (cdf[column + 1] - cdf[column]) / total();
  }

private:
  double* columnsOf(int row) { return &columnCdf_[std::size_t(row) * (columns_ + 1)]; }
  const double* columnsOf(int row) const { return &columnCdf_[std::size_t(row) * (columns_ + 1)]; }
  static int pickFrom(const double* cdf, int n, double target) {
    const int k = int(std::upper_bound(cdf + 1, cdf + n + 1, target) - (cdf + 1));
    int index = std::min(k, n - 1);
    while (index > 0 && cdf[index + 1] == cdf[index]) --index; // never a zero-weight texel
    while (index < n - 1 && cdf[index + 1] == cdf[index]) ++index;
    return index;
  }
  int rows_, columns_;
  std::vector<double> rowCdf_, columnCdf_;
};

// Importance sampling of one environment map; pdf is per unit solid angle.
class MapSampler {
public:
  virtual ~MapSampler() = default;
  virtual bool usable() const = 0;
  virtual glm::dvec3 sample(Rng& rng, double& pdf) const = 0;
  virtual double pdf(const glm::dvec3& d) const = 0;
};

// Within a lat-long texel, uniform in solid angle (phi and cos theta uniform).
class LatLongSampler final : public MapSampler {
public:
  LatLongSampler(const Image& map, double intensity)
      : width_(map.width), height_(map.height), table_(map.height, map.width) {
    for (int j = 0; j < height_; ++j)
      for (int i = 0; i < width_; ++i) {
        const float* px = map.pixel(i, j);
        table_.set(j, i, intensity * luminance({px[0], px[1], px[2]}) * texelSolidAngle(j));
      }
  }
  bool usable() const override { return table_.total() > 0; }
  double texelSolidAngle(int row) const {
    return 2.0 * kPi / width_ *
           (std::cos(kPi * row / height_) - std::cos(kPi * (row + 1) / height_));
  }
  glm::dvec3 sample(Rng& rng, double& pdf) const override {
    int j, i;
    table_.pick(rng, j, i);
    const double phi = 2.0 * kPi * ((i + rng.uniform()) / width_ - 0.5);
    const double c0 = std::cos(kPi * j / height_), c1 = std::cos(kPi * (j + 1) / height_);
    const double cosTheta = c0 + rng.uniform() * (c1 - c0);
    const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
    pdf = table_.probability(j, i) / texelSolidAngle(j);
    return {sinTheta * std::cos(phi), cosTheta, sinTheta * std::sin(phi)};
  }
  double pdf(const glm::dvec3& d) const override {
    const LatLongTexel t = latLongTexelOf(d, width_, height_);
    return table_.probability(t.row, t.column) / texelSolidAngle(t.row);
  }

private:
  int width_, height_;
  TexelTable table_;
};

// Rows are face * size + row. Within a texel, uniform in (s, t): its density per solid angle is
// (1 + s^2 + t^2)^(3/2) / (ds dt), the inverse of the area element.
class CubeSampler final : public MapSampler {
public:
  CubeSampler(const CubeMap& cube, double intensity)
      : size_(cube.size), table_(6 * cube.size, cube.size) {
    for (int f = 0; f < 6; ++f)
      for (int j = 0; j < size_; ++j)
        for (int i = 0; i < size_; ++i) {
          const float* px = cube.faces[f].pixel(i, j);
          table_.set(f * size_ + j, i,
                     intensity * luminance({px[0], px[1], px[2]}) *
                         cubeSolidAngle(edge(i), edge(i + 1), edge(j), edge(j + 1)));
        }
  }
  bool usable() const override { return table_.total() > 0; }
  glm::dvec3 sample(Rng& rng, double& pdf) const override {
    int row, i;
    table_.pick(rng, row, i);
    const int face = row / size_, j = row % size_;
    const double s = edge(i) + rng.uniform() * (edge(i + 1) - edge(i));
    const double t = edge(j) + rng.uniform() * (edge(j + 1) - edge(j));
    pdf = density(row, i, s, t);
    return glm::normalize(cubeDirection(face, s, t));
  }
  double pdf(const glm::dvec3& d) const override {
    const CubeTexel t = cubeTexelOf(d, size_);
    return density(t.face * size_ + t.row, t.column, t.s, t.t);
  }

private:
  double edge(int k) const { return -1.0 + 2.0 * k / size_; }
  double density(int row, int column, double s, double t) const {
    const double side = 2.0 / size_, r2 = 1.0 + s * s + t * t;
    return table_.probability(row, column) * r2 * std::sqrt(r2) / (side * side);
  }
  int size_;
  TexelTable table_;
};

// A cone of uniform radiance: a spherical light (at a finite distance) or a disc at infinity.
struct Cone {
  glm::dvec3 axis;
  double cosHalfAngle;
  glm::dvec3 radiance;
  const SphericalLightSource* light; // null for a disc at infinity
};

} // namespace

double bandLimitedCosine(int order, double x) {
  double k = 0.0;
  for (int l = 0; l < order; ++l)
    k += clampedCosineCoefficient(l) * (2.0 * l + 1.0) / (4.0 * kPi) * legendre(l, x);
  return k;
}

// A mesh with cut-outs as its Embree filter sees it.
struct MaskedMesh {
  const Scene* scene;
  const Mesh* mesh;
};

// Hits where the material is cut out (Material::alphaMask) are no hits: rays go on through.
void passCutOuts(const RTCFilterFunctionNArguments* args) {
  const auto* m = static_cast<const MaskedMesh*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] == -1 &&
        cutOut(*m->scene, *m->mesh, RTCHitN_primID(args->hit, args->N, i),
               RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i)))
      args->valid[i] = 0;
}

struct Renderer::Impl {
  Scene scene;
  Settings settings;
  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;
  std::vector<std::unique_ptr<MaskedMesh>> masked;
  double epsilon = 1e-5; // shadow-ray offset, relative to the scene's size
  std::vector<const EnvironmentSource*> smooth, discs, directionals;
  ShRgb fallbackSh; // Scene::environment, when the scene has no sources
  std::unique_ptr<MapSampler> mapSampler;
  glm::dmat3 mapRotation{1.0}; // the sampled map's orientation: world = mapRotation * its frame
  std::vector<Cone> discCones; // the discs at infinity: the same from every point

  ~Impl() {
    if (rtc) rtcReleaseScene(rtc);
    if (device) rtcReleaseDevice(device);
  }

  // The band limit weighs only the light arriving at the point asked about; light reflected on
  // the way there is always weighed by the clamped cosine (that is the physics).
  double kernel(double cosine, bool top) const {
    return top && settings.bandLimit > 0 ? bandLimitedCosine(settings.bandLimit, cosine)
                                         : std::max(0.0, cosine);
  }
  bool full() const { return settings.mode == Mode::Full; }

  glm::dvec3 smoothRadiance(const glm::dvec3& world) const {
    glm::dvec3 sum(0.0);
    for (const EnvironmentSource* s : smooth) {
      const glm::dvec3 d = glm::transpose(s->rotation) * world; // in the source's own frame
      glm::dvec3 v(0.0);
      switch (s->kind) {
      case EnvironmentSource::Kind::LatLongMap:
        v = latLongValue(*s->latLong, d);
        break;
      case EnvironmentSource::Kind::CubeMap:
        v = cubeValue(*s->cube, d);
        break;
      case EnvironmentSource::Kind::Coefficients:
        v = shRadiance(s->coefficients, d);
        break;
      case EnvironmentSource::Kind::Hemisphere:
        v = glm::dot(d, s->direction) > 0 ? s->sky : s->ground;
        break;
      default:
        break;
      }
      sum += s->intensity * v;
    }
    if (fallbackSh.order > 0) sum += shRadiance(fallbackSh, world);
    return sum;
  }

  bool occluded(const glm::dvec3& origin, const glm::dvec3& d, double distance) const {
    if (!rtc) return false;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r{};
    r.org_x = float(origin.x), r.org_y = float(origin.y), r.org_z = float(origin.z);
    r.dir_x = float(d.x), r.dir_y = float(d.y), r.dir_z = float(d.z);
    r.tnear = 0.0f;
    r.tfar = std::isfinite(distance) ? float(distance) : std::numeric_limits<float>::infinity();
    r.mask = 0xffffffffu;
    r.flags = 0;
    rtcOccluded1(rtc, &ctx, &r);
    return r.tfar < 0.0f;
  }

  struct Hit {
    bool found = false;
    glm::dvec3 position, normal; // normal faces the ray's origin
    int material = 0;
    glm::dvec3 albedo{0.0};   // the material's, its texture point-sampled at the hit
    glm::dvec3 emission{0.0}; // the same for its emission
  };
  Hit intersect(const glm::dvec3& origin, const glm::dvec3& d) const {
    Hit h;
    if (!rtc) return h;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = float(origin.x), rh.ray.org_y = float(origin.y), rh.ray.org_z = float(origin.z);
    rh.ray.dir_x = float(d.x), rh.ray.dir_y = float(d.y), rh.ray.dir_z = float(d.z);
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtc, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    const Mesh& m = scene.meshes[rh.hit.geomID];
    const std::uint32_t* tri = &m.indices[std::size_t(rh.hit.primID) * 3];
    const double u = rh.hit.u, v = rh.hit.v;
    h.found = true;
    h.position = origin + double(rh.ray.tfar) * d;
    glm::dvec3 n = (1.0 - u - v) * glm::dvec3(m.normals[tri[0]]) +
                   u * glm::dvec3(m.normals[tri[1]]) + v * glm::dvec3(m.normals[tri[2]]);
    if (!(glm::dot(n, n) > 0)) n = glm::dvec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    n = glm::normalize(n);
    h.normal = glm::dot(n, d) > 0 ? -n : n; // two-sided: the side the ray arrives from
    h.material = m.material;
    // A point lookup (footprint 0): averaged over the paths, the texture's surface integral.
    const glm::vec2 uv = texcoordAt(m, rh.hit.primID, u, v);
    h.albedo = glm::dvec3(scene.materials[std::size_t(m.material)].albedoAt(uv, 0.0f));
    h.emission = glm::dvec3(scene.materials[std::size_t(m.material)].emissionAt(uv, 0.0f));
    return h;
  }

  // Calls f(cone) for every cone seen from p (spherical lights, then discs) and returns the light
  // of the lights that enclose p: inside a light, it fills every direction and the kernel
  // integrates to pi.
  template <class F> glm::dvec3 forEachCone(const glm::dvec3& p, F&& f) const {
    glm::dvec3 enclosing(0.0);
    for (const auto& l : scene.sphericalLights) {
      const glm::dvec3 toCentre = glm::dvec3(l.position) - p;
      const double d = glm::length(toCentre), r = l.radius;
      if (r <= 0) continue;
      if (d <= r) {
        enclosing += glm::dvec3(l.radiance) * kPi;
        continue;
      }
      f(Cone{toCentre / d, std::sqrt(std::max(0.0, d * d - r * r)) / d, glm::dvec3(l.radiance),
             &l});
    }
    for (const Cone& c : discCones) f(c);
    return enclosing;
  }

  // Distance along unit d from p to the front of the sphere (centre c, radius r).
  static double sphereDistance(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& c,
                               double r) {
    const glm::dvec3 oc = c - p;
    const double b = glm::dot(oc, d);
    const double disc = b * b - glm::dot(oc, oc) + r * r;
    return b - std::sqrt(std::max(0.0, disc));
  }

  // Full mode treats spherical lights as opaque geometry: whether one lies along the ray before
  // `distance` (skipping the one sampled).
  bool lightInTheWay(const glm::dvec3& origin, const glm::dvec3& d, double distance,
                     const SphericalLightSource* skip = nullptr) const {
    for (const auto& l : scene.sphericalLights) {
      if (&l == skip || !(l.radius > 0)) continue;
      const glm::dvec3 oc = glm::dvec3(l.position) - origin;
      const double r2 = double(l.radius) * l.radius, b = glm::dot(oc, d);
      const double disc = b * b - glm::dot(oc, oc) + r2;
      if (glm::dot(oc, oc) <= r2) return true; // inside a light, it fills every direction
      if (b > 0 && disc >= 0 && b - std::sqrt(disc) < distance) return true;
    }
    return false;
  }
  bool blocked(const glm::dvec3& origin, const glm::dvec3& d, double distance,
               const SphericalLightSource* skip = nullptr) const {
    return lightInTheWay(origin, d, distance, skip) || occluded(origin, d, distance);
  }

  // One estimate of E(p, n); `reflections` reflections remain for light reaching p.
  glm::dvec3 irradianceSample(const glm::dvec3& p, const glm::dvec3& n, int reflections, Rng& rng,
                              bool top = true) const {
    glm::dvec3 e(0.0);
    const glm::dvec3 origin = p + epsilon * n;
    e += forEachCone(p, [&](const Cone& c) {
      const double cosTheta = 1.0 - rng.uniform() * (1.0 - c.cosHalfAngle);
      const glm::dvec3 w = around(c.axis, cosTheta, 2.0 * kPi * rng.uniform());
      const double weight = kernel(glm::dot(n, w), top);
      if (weight == 0.0) return;
      if (full()) {
        const double distance =
            c.light ? sphereDistance(origin, w, glm::dvec3(c.light->position), c.light->radius) *
                          (1.0 - 1e-7)
                    : std::numeric_limits<double>::infinity();
        if (blocked(origin, w, distance, c.light)) return;
      }
      e += c.radiance * weight * (2.0 * kPi * (1.0 - c.cosHalfAngle));
    });
    for (const EnvironmentSource* s : directionals) {
      const glm::dvec3 toLight = s->rotation * s->direction;
      const double weight = kernel(glm::dot(n, toLight), top);
      if (weight == 0.0) continue;
      if (full() && blocked(origin, toLight, std::numeric_limits<double>::infinity())) continue;
      e += s->intensity * s->color * weight;
    }
    const bool uniformSphere = top && settings.bandLimit > 0;
    auto strategyPdf = [&](const glm::dvec3& w) {
      return uniformSphere ? 1.0 / (4.0 * kPi) : std::max(0.0, glm::dot(n, w)) / kPi;
    };
    // The map's strategy, weighted by the balance heuristic against the other.
    if (mapSampler && !smooth.empty()) {
      double pMap; // a rotation keeps solid angles: the density carries over unchanged
      const glm::dvec3 w = mapRotation * mapSampler->sample(rng, pMap);
      const double weight = kernel(glm::dot(n, w), top);
      if (weight != 0.0 && pMap > 0 &&
          !(full() && blocked(origin, w, std::numeric_limits<double>::infinity())))
        e += smoothRadiance(w) * weight / (pMap + strategyPdf(w));
    }
    // The cosine (or uniform) strategy; in Full mode also the path's next segment.
    glm::dvec3 w;
    if (uniformSphere) {
      const double z = 1.0 - 2.0 * rng.uniform();
      w = around(n, z, 2.0 * kPi * rng.uniform());
    } else {
      w = around(n, std::sqrt(rng.uniform()), 2.0 * kPi * rng.uniform());
    }
    const double pStrategy = strategyPdf(w);
    if (pStrategy <= 0) return e;
    const double pMap =
        mapSampler && !smooth.empty() ? mapSampler->pdf(glm::transpose(mapRotation) * w) : 0.0;
    const double weight = kernel(glm::dot(n, w), top);
    if (full()) {
      const Hit h = intersect(origin, w);
      // A light in front: its light came by its cone samples, and it hides what lies behind.
      const double hitDistance =
          h.found ? glm::length(h.position - origin) : std::numeric_limits<double>::infinity();
      if (lightInTheWay(origin, w, hitDistance)) return e;
      if (h.found) {
        const Material& m = scene.materials[h.material];
        glm::dvec3 exit = h.emission;
        if (reflections > 1)
          exit +=
              h.albedo / kPi * irradianceSample(h.position, h.normal, reflections - 1, rng, false);
        return e + exit * weight / pStrategy;
      }
    }
    if (!smooth.empty() || fallbackSh.order > 0)
      e += smoothRadiance(w) * weight / (pStrategy + pMap);
    return e;
  }
};

namespace {

void checkSettings(const Settings& s) {
  if (s.samplesPerPixel < 1) throw Error("reference: samples per pixel must be >= 1");
  if (s.mode == Mode::Full && s.bounces < 1) throw Error("reference: bounces must be >= 1");
  if (s.bandLimit < 0 || s.bandLimit > 16) throw Error("reference: band limit must be 0..16");
}

} // namespace

Renderer::Renderer(const Scene& scene, Settings settings) : impl_(std::make_unique<Impl>()) {
  checkSettings(settings);
  validateScene(scene);
  Impl& im = *impl_;
  im.scene = scene;
  im.settings = std::move(settings);
  using Kind = EnvironmentSource::Kind;
  for (const EnvironmentSource& s : im.scene.environmentSources) {
    if (s.kind == Kind::Disc)
      im.discs.push_back(&s);
    else if (s.kind == Kind::Directional)
      im.directionals.push_back(&s);
    else
      im.smooth.push_back(&s);
  }
  if (im.scene.environmentSources.empty() && im.scene.environment.order > 0)
    im.fallbackSh = im.scene.environment;
  // Importance-sample the first map (lat-long or cube). Both strategies evaluate the whole smooth
  // sky and the balance heuristic weighs them, so every other term stays unbiased; it is reached
  // mostly through the cosine (or uniform) strategy.
  for (const EnvironmentSource* s : im.smooth) {
    std::unique_ptr<MapSampler> sampler;
    if (s->kind == Kind::LatLongMap)
      sampler = std::make_unique<LatLongSampler>(*s->latLong, s->intensity);
    else if (s->kind == Kind::CubeMap)
      sampler = std::make_unique<CubeSampler>(*s->cube, s->intensity);
    if (sampler && sampler->usable()) {
      im.mapSampler = std::move(sampler);
      im.mapRotation = s->rotation;
      break;
    }
  }
  for (const EnvironmentSource* s : im.discs)
    if (s->halfAngle > 0)
      im.discCones.push_back(
          {s->direction, std::cos(std::min(s->halfAngle, kPi)), s->intensity * s->color, nullptr});
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const Mesh& m : im.scene.meshes)
    for (const auto& q : m.positions) {
      lo = glm::min(lo, glm::dvec3(q));
      hi = glm::max(hi, glm::dvec3(q));
    }
  if (!im.scene.meshes.empty()) im.epsilon = std::max(1e-7, 1e-5 * glm::length(hi - lo));
  if (im.full() && !im.scene.meshes.empty()) {
    im.device = rtcNewDevice(nullptr);
    if (!im.device) throw Error("reference: Embree could not create a device");
    im.rtc = rtcNewScene(im.device);
    // Watertight: in Embree's default mode rays slip through the shared edges of a closed room
    // (1.7 % of a bounce's sky rays inside a closed box, found by the bake's white furnace).
    rtcSetSceneFlags(im.rtc, RTC_SCENE_FLAG_ROBUST);
    for (const Mesh& m : im.scene.meshes) {
      RTCGeometry g = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.positions.size()));
      for (std::size_t i = 0; i < m.positions.size(); ++i)
        v[3 * i] = m.positions[i].x, v[3 * i + 1] = m.positions[i].y,
              v[3 * i + 2] = m.positions[i].z;
      auto* idx = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                  3 * sizeof(unsigned), m.indices.size() / 3));
      std::copy(m.indices.begin(), m.indices.end(), idx);
      if (im.scene.materials[std::size_t(m.material)].alphaMask) {
        im.masked.push_back(std::make_unique<MaskedMesh>(MaskedMesh{&im.scene, &m}));
        rtcSetGeometryUserData(g, im.masked.back().get());
        rtcSetGeometryIntersectFilterFunction(g, &passCutOuts);
        rtcSetGeometryOccludedFilterFunction(g, &passCutOuts);
      }
      rtcCommitGeometry(g);
      rtcAttachGeometry(im.rtc, g); // ids 0, 1, ... in mesh order
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(im.rtc);
  }
}

Renderer::~Renderer() = default;

Renderer::Estimate Renderer::irradiance(const glm::dvec3& p, const glm::dvec3& n, int samples,
                                        std::uint64_t stream) const {
  if (samples < 1) throw Error("reference: samples must be >= 1");
  const glm::dvec3 unit = unitDirection(n, "normal");
  glm::dvec3 sum(0.0), sumSquares(0.0);
  for (int k = 0; k < samples; ++k) {
    Rng rng{streamSeed(impl_->settings.seed, stream, std::uint64_t(k))};
    const glm::dvec3 e = impl_->irradianceSample(p, unit, impl_->settings.bounces, rng);
    sum += e;
    sumSquares += e * e;
  }
  Estimate out;
  out.value = sum / double(samples);
  const glm::dvec3 variance =
      glm::max(glm::dvec3(0.0), sumSquares / double(samples) - out.value * out.value);
  out.standardError = glm::sqrt(variance / double(std::max(1, samples - 1)));
  return out;
}

Result Renderer::render(int width, int height) const {
  const Impl& im = *impl_;
  const cpu_ref::GBuffer gb = cpu_ref::rasterize(im.scene, width, height);
  Result out;
  out.image = Image(width, height);
  out.standardError = Image(width, height);
  const int spp = im.settings.samplesPerPixel;
  std::atomic<int> rowsDone{0};
  std::mutex progressMutex;
  detail::parallelFor(0, height, [&](int y) {
    for (int x = 0; x < width; ++x) {
      const std::size_t i = std::size_t(y) * width + x;
      if (gb.material[i] < 0) continue;
      const Material& m = im.scene.materials[gb.material[i]];
      const glm::dvec3 albedo(m.albedoAt(gb.texcoord[i], gb.texcoordFootprint[i])),
          emission(m.emissionAt(gb.texcoord[i], gb.texcoordFootprint[i]));
      const glm::dvec3 p(gb.position[i]);
      glm::dvec3 n(gb.normal[i]);
      if (!(glm::dot(n, n) > 0)) continue;
      n = glm::normalize(n);
      glm::dvec3 sum(0.0), sumSquares(0.0);
      for (int k = 0; k < spp; ++k) {
        Rng rng{streamSeed(im.settings.seed, i, std::uint64_t(k))};
        const glm::dvec3 exit =
            emission + albedo / kPi * im.irradianceSample(p, n, im.settings.bounces, rng);
        sum += exit;
        sumSquares += exit * exit;
      }
      const glm::dvec3 mean = sum / double(spp);
      const glm::dvec3 variance = glm::max(glm::dvec3(0.0), sumSquares / double(spp) - mean * mean);
      const glm::dvec3 error = glm::sqrt(variance / double(std::max(1, spp - 1)));
      float* px = out.image.pixel(x, y);
      float* ex = out.standardError.pixel(x, y);
      for (int c = 0; c < 3; ++c) px[c] = float(mean[c]), ex[c] = float(error[c]);
    }
    const int done = ++rowsDone;
    if (im.settings.progress) {
      std::lock_guard<std::mutex> lock(progressMutex);
      im.settings.progress(done, height);
    }
  });
  double radiance = 0, error = 0;
  std::size_t covered = 0;
  for (std::size_t i = 0; i < gb.material.size(); ++i) {
    if (gb.material[i] < 0) continue;
    ++covered;
    for (int c = 0; c < 3; ++c) {
      radiance += out.image.rgb[3 * i + c];
      error += out.standardError.rgb[3 * i + c];
    }
  }
  if (covered) {
    out.meanRadiance = radiance / double(3 * covered);
    out.meanStandardError = error / double(3 * covered);
  }
  return out;
}

Result render(const Scene& scene, int width, int height, const Settings& settings) {
  return Renderer(scene, settings).render(width, height);
}

Score score(const Image& got, const Result& truth, const Image* gotNoise) {
  const std::size_t n = truth.image.rgb.size();
  if (got.rgb.size() != n || truth.standardError.rgb.size() != n ||
      (gotNoise && gotNoise->rgb.size() != n))
    throw Error("an image scored against the reference must have the reference's size");
  double sumGot = 0, sumTruth = 0, squared = 0, squaredTruth = 0, noise = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = truth.image.rgb[i], d = got.rgb[i] - t, e = truth.standardError.rgb[i];
    sumGot += got.rgb[i];
    sumTruth += t;
    squared += d * d;
    squaredTruth += t * t;
    noise += e * e + (gotNoise ? double(gotNoise->rgb[i]) * gotNoise->rgb[i] : 0.0);
  }
  return {sumGot / sumTruth, std::sqrt(std::max(0.0, squared - noise) / squaredTruth)};
}

} // namespace prtlight::reference
