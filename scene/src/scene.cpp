#include <prtlight/scene/scene.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/sh/sh.hpp>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>

namespace prtlight {

glm::mat4 Camera::clipFromWorld(float aspect) const {
  const glm::mat4 viewFromWorld = glm::lookAt(position, target, up);
  const glm::mat4 clipFromView =
      glm::perspective(glm::radians(fovYDegrees), aspect, nearPlane, farPlane);
  return clipFromView * viewFromWorld;
}

ShRgb environmentDirectTerms(const Scene& scene, int order) {
  ShRgb sum(order);
  for (const EnvironmentSource& src : scene.environmentSources) {
    // Turned as the scene parser turns a term: its light from d arrives from rotation * d.
    const glm::dvec3 d = src.rotation * src.direction;
    ShRgb term;
    if (src.kind == EnvironmentSource::Kind::Directional)
      term = directionalLight(order, d, src.color);
    else if (src.kind == EnvironmentSource::Kind::Disc)
      term = discLight(order, d, src.halfAngle, src.color);
    else
      continue;
    term *= src.intensity;
    sum += term;
  }
  return sum;
}

Mesh makeSphere(const glm::vec3& center, float radius, int segments, int material) {
  Mesh m;
  m.material = material;
  const int rings = segments / 2;
  for (int i = 0; i <= rings; ++i) {
    const float theta = std::numbers::pi_v<float> * float(i) / float(rings);
    for (int j = 0; j <= segments; ++j) {
      const float phi = 2.0f * std::numbers::pi_v<float> * float(j) / float(segments);
      const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta),
                        -std::sin(theta) * std::sin(phi));
      m.normals.push_back(n);
      m.positions.push_back(center + radius * n);
    }
  }
  const int stride = segments + 1;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t a = i * stride + j, b = a + stride, c = b + 1, d = a + 1;
      if (i != 0) m.indices.insert(m.indices.end(), {a, b, d});
      if (i != rings - 1) m.indices.insert(m.indices.end(), {d, b, c});
    }
  return m;
}

namespace {

ShRgb lightsAt(const Scene& scene, const glm::dvec3& p) {
  ShRgb sum(scene.shOrder);
  for (const auto& l : scene.sphericalLights)
    sum += sphereLight(scene.shOrder, glm::dvec3(l.position), l.radius, p, glm::dvec3(l.radiance));
  if (scene.environment.order > 0)
    sum += withOrder(toConvention(scene.environment, ShConvention::CondonShortley), scene.shOrder);
  return sum;
}

} // namespace

ProbeSampleSource probeSampleFromLights(const Scene& scene, const glm::vec3& p, double h) {
  ProbeSampleSource s;
  s.position = p;
  s.radiance = lightsAt(scene, glm::dvec3(p));
  const int n = coeffCount(scene.shOrder);
  s.gradient.assign(3 * n, glm::dvec3(0.0));
  for (int axis = 0; axis < 3; ++axis) {
    glm::dvec3 step(0.0);
    step[axis] = h;
    const ShRgb plus = lightsAt(scene, glm::dvec3(p) + step),
                minus = lightsAt(scene, glm::dvec3(p) - step);
    for (int i = 0; i < n; ++i)
      s.gradient[3 * i + axis] = (plus.coeffs[i] - minus.coeffs[i]) / (2.0 * h);
  }
  return s;
}

namespace {

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  template <class T> void vec(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (n) bytes(v.data(), n * sizeof(T));
  }
  template <class T> void value(const T& v) { bytes(&v, sizeof v); }
};

} // namespace

glm::vec3 Material::albedoAt(glm::vec2 uv, float footprint) const {
  if (!albedoTexture) return albedo;
  return albedo * glm::vec3(albedoTexture->sample(uv, footprint));
}

glm::vec3 Material::meanAlbedo() const {
  if (!albedoTexture) return albedo;
  const std::vector<float> texels = albedoTexture->finestLevel();
  glm::dvec3 sum(0.0);
  for (std::size_t i = 0; i + 3 < texels.size(); i += 4)
    sum += glm::dvec3(texels[i], texels[i + 1], texels[i + 2]);
  const double n = double(texels.size() / 4);
  return n > 0 ? albedo * glm::vec3(sum / n) : albedo;
}

glm::vec3 Material::emissionAt(glm::vec2 uv, float footprint) const {
  if (!emissionTexture) return emission;
  return emission * glm::vec3(emissionTexture->sample(uv, footprint));
}

bool Material::cutAt(glm::vec2 uv, float footprint) const {
  if (!alphaMask) return false;
  const float a = albedoTexture ? alpha * albedoTexture->sample(uv, footprint).a : alpha;
  return a < alphaCutoff;
}

bool cutOut(const Scene& scene, const Mesh& m, std::size_t triangle, double u, double v) {
  const Material& material = scene.materials[std::size_t(m.material)];
  return material.alphaMask && material.cutAt(texcoordAt(m, triangle, u, v), 0.0f);
}

glm::vec2 texcoordAt(const Mesh& m, std::size_t triangle, double u, double v) {
  if (m.texcoords.empty()) return glm::vec2(0.0f);
  const std::uint32_t* t = &m.indices[3 * triangle];
  const glm::dvec2 a(m.texcoords[t[0]]), b(m.texcoords[t[1]]), c(m.texcoords[t[2]]);
  return glm::vec2((1.0 - u - v) * a + u * b + v * c);
}

float uvFootprint(const Mesh& m, std::size_t triangle, double worldWidth) {
  if (m.texcoords.empty() || !(worldWidth > 0)) return 0.0f;
  const std::uint32_t* t = &m.indices[3 * triangle];
  const glm::dvec3 p0(m.positions[t[0]]), p1(m.positions[t[1]]), p2(m.positions[t[2]]);
  const glm::dvec2 q0(m.texcoords[t[0]]), q1(m.texcoords[t[1]]), q2(m.texcoords[t[2]]);
  const double worldArea = glm::length(glm::cross(p1 - p0, p2 - p0));
  const glm::dvec2 e1 = q1 - q0, e2 = q2 - q0;
  const double uvArea = std::abs(e1.x * e2.y - e1.y * e2.x);
  if (!(worldArea > 0)) return 0.0f;
  return float(worldWidth * std::sqrt(uvArea / worldArea));
}

Scene litThroughVolume(Scene scene, std::shared_ptr<const RadianceVolume> volume) {
  const BakeRecord record = volume->bake;
  scene.lightingVolume = std::move(volume);
  std::vector<SphericalLightSource> perPixel;
  for (std::size_t li = 0; li < scene.sphericalLights.size(); ++li)
    if (li < 32 && (record.perPixelLights & (1u << li)))
      perPixel.push_back(scene.sphericalLights[li]);
  scene.sphericalLights = std::move(perPixel);
  if (record.content == VolumeContent::SkyAndIndirect) {
    scene.environment = environmentDirectTerms(scene, scene.shOrder);
    std::vector<EnvironmentSource> direct;
    for (const EnvironmentSource& src : scene.environmentSources)
      if (src.kind == EnvironmentSource::Kind::Directional ||
          src.kind == EnvironmentSource::Kind::Disc)
        direct.push_back(src);
    scene.environmentSources = std::move(direct);
  } else if (record.content == VolumeContent::Everything) {
    scene.environment = ShRgb();
    scene.environmentSources.clear();
  } // IndirectOnly: the whole sky per pixel, as the scene gives it
  scene.environmentDetail = ShRgb();
  scene.probeSamples.clear();
  return scene;
}

std::uint64_t contentHash(const Scene& scene) {
  Fnv1a f;
  f.value(scene.shOrder);
  f.value(std::uint64_t(scene.meshes.size()));
  for (const Mesh& m : scene.meshes) {
    f.vec(m.positions);
    f.vec(m.normals);
    f.vec(m.indices);
    f.vec(m.texcoords);
    f.value(m.vertexRadiancePerAlbedo);
    f.value(m.material);
  }
  f.value(std::uint64_t(scene.materials.size()));
  for (const Material& m : scene.materials) {
    f.value(m.albedo);
    f.value(m.emission);
    f.value(m.albedoTexture ? m.albedoTexture->contentHash : std::uint64_t(0));
    f.value(m.emissionTexture ? m.emissionTexture->contentHash : std::uint64_t(0));
    f.value(m.alphaMask);
    f.value(m.alpha);
    f.value(m.alphaCutoff);
    f.value(m.doubleSided);
  }
  f.value(std::uint64_t(scene.sphericalLights.size()));
  for (const auto& l : scene.sphericalLights) {
    f.value(l.position);
    f.value(l.radius);
    f.value(l.radiance);
  }
  f.value(scene.environment.order);
  f.value(int(scene.environment.convention));
  f.vec(scene.environment.coeffs);
  // The sources too: two maps with the same projected SH are still different skies (the texels
  // a bake's rays escape to, a sun's disc), so their pixels count.
  f.value(std::uint64_t(scene.environmentSources.size()));
  for (const EnvironmentSource& e : scene.environmentSources) {
    f.value(int(e.kind));
    f.value(e.intensity);
    f.value(e.direction);
    f.value(e.color);
    f.value(e.halfAngle);
    f.value(e.sky);
    f.value(e.ground);
    for (int c = 0; c < 3; ++c) f.value(e.rotation[c]);
    f.vec(e.coefficients.coeffs);
    if (e.latLong) {
      f.value(e.latLong->width);
      f.vec(e.latLong->rgb);
    }
    if (e.cube)
      for (const Image& face : e.cube->faces) f.vec(face.rgb);
  }
  return f.h;
}

void validateScene(const Scene& scene) {
  for (std::size_t k = 0; k < scene.meshes.size(); ++k) {
    const Mesh& m = scene.meshes[k];
    const std::string name = "mesh " + std::to_string(k);
    if (m.positions.empty() || m.indices.empty()) throw Error(name + " is empty");
    if (m.normals.size() != m.positions.size())
      throw Error(name + " needs one normal per position");
    if (m.indices.size() % 3) throw Error(name + " index count is not a multiple of 3");
    for (std::uint32_t i : m.indices)
      if (i >= m.positions.size()) throw Error(name + " has an index out of range");
    for (const auto& p : m.positions)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw Error(name + " has a non-finite position");
    for (std::size_t i = 0; i < m.normals.size(); ++i) {
      const glm::vec3& n = m.normals[i];
      if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z) ||
          !(glm::length(n) > 0.5f))
        throw Error(name + " vertex " + std::to_string(i) +
                    " has a normal that is not a unit vector");
    }
    if (!m.texcoords.empty() && m.texcoords.size() != m.positions.size())
      throw Error(name + " needs one texture coordinate per position (or none)");
    for (const auto& t : m.texcoords)
      if (!std::isfinite(t.x) || !std::isfinite(t.y))
        throw Error(name + " has a non-finite texture coordinate");
    if (m.material >= 0 && m.material < int(scene.materials.size()) &&
        (scene.materials[std::size_t(m.material)].albedoTexture ||
         scene.materials[std::size_t(m.material)].emissionTexture) &&
        m.texcoords.empty())
      throw Error(name + " has a textured material but no texture coordinates");
    if (!m.vertexRadiance.empty() && m.vertexRadiance.size() != m.positions.size())
      throw Error(name + " needs one vertex radiance per position (or none)");
    for (const auto& c : m.vertexRadiance)
      if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
        throw Error(name + " has a non-finite vertex radiance");
  }
  validateLighting(scene);
}

void validateLighting(const Scene& scene) {
  if (scene.shOrder < 2 || scene.shOrder > 5) throw Error("scene sh_order must be 2..5");
  for (std::size_t k = 0; k < scene.meshes.size(); ++k)
    if (scene.meshes[k].material < 0 || scene.meshes[k].material >= int(scene.materials.size()))
      throw Error("mesh " + std::to_string(k) + " names a missing material");
  const Camera& c = scene.camera;
  if (!(c.fovYDegrees > 0.0f && c.fovYDegrees < 180.0f))
    throw Error("camera.fov_y_degrees must be in (0, 180)");
  if (!(c.nearPlane > 0.0f && c.farPlane > c.nearPlane)) throw Error("camera needs 0 < near < far");
  if (glm::length(c.target - c.position) == 0.0f)
    throw Error("camera.target equals camera.position");
  // glm::lookAt needs an up that is not along the view: along it, every pixel is NaN.
  if (!(glm::length(glm::cross(glm::normalize(c.target - c.position), glm::normalize(c.up))) >
        1e-4f))
    throw Error("camera.up is zero or along the view direction (target - position); give one "
                "across it");
  if (scene.lightingVolume && scene.lightingVolume->gradients.empty())
    throw Error("the lighting volume needs gradients");
  for (const auto& l : scene.sphericalLights)
    if (!(l.radius >= 0.0f) || !std::isfinite(l.radius))
      throw Error("spherical light radius must be finite and >= 0");
}

ShRgb bakeEnvironment(const Scene& scene) {
  const ShRgb env = toConvention(scene.environment, ShConvention::CondonShortley);
  if (env.order == 0 || scene.environmentDetail.order <= env.order) return env;
  const ShRgb detail = toConvention(scene.environmentDetail, ShConvention::CondonShortley);
  const ShRgb head = withOrder(detail, env.order);
  double largest = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < env.coeffs.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      largest = std::max(largest, std::abs(env.coeffs[i][c]));
      worst = std::max(worst, std::abs(env.coeffs[i][c] - head.coeffs[i][c]));
    }
  return worst <= 1e-9 * largest ? detail : env;
}

void rotateEnvironment(Scene& scene, const glm::dmat3& R) {
  if (scene.environment.order > 0) scene.environment = rotate(scene.environment, R);
  if (scene.environmentDetail.order > 0)
    scene.environmentDetail = rotate(scene.environmentDetail, R);
  for (EnvironmentSource& s : scene.environmentSources) s.rotation = R * s.rotation;
}

glm::dvec3 environmentRadiance(const Scene& scene, const glm::dvec3& world) {
  using Kind = EnvironmentSource::Kind;
  if (scene.environmentSources.empty())
    return scene.environment.order > 0 ? evalSh(scene.environment, world) : glm::dvec3(0.0);
  glm::dvec3 sum(0.0);
  for (const EnvironmentSource& s : scene.environmentSources) {
    const glm::dvec3 d = glm::transpose(s.rotation) * world; // in the term's own frame
    glm::dvec3 v(0.0);
    switch (s.kind) {
    case Kind::LatLongMap:
      v = sampleLatLong(*s.latLong, d);
      break;
    case Kind::CubeMap:
      v = sampleCubeMap(*s.cube, d);
      break;
    case Kind::Coefficients:
      v = evalSh(s.coefficients, d);
      break;
    case Kind::Disc:
      if (glm::dot(d, glm::normalize(s.direction)) >= std::cos(s.halfAngle)) v = s.color;
      break;
    case Kind::Hemisphere:
      v = glm::dot(d, s.direction) > 0 ? s.sky : s.ground;
      break;
    case Kind::Directional:
      break; // a delta: it lights surfaces, but no pixel sees it
    }
    sum += s.intensity * v;
  }
  return sum;
}

void drawBackground(const Scene& scene, Image& image, const std::vector<std::uint8_t>& covered) {
  const int w = image.width, h = image.height;
  if (covered.size() != std::size_t(w) * h)
    throw Error("drawBackground: the coverage does not match the image size");
  const glm::dmat4 worldFromClip =
      glm::inverse(glm::dmat4(scene.camera.clipFromWorld(float(w) / float(h))));
  const glm::dvec3 eye(scene.camera.position);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (covered[std::size_t(y) * w + x]) continue;
      // Row 0 is the top: clip y = +1 there.
      const glm::dvec4 far = worldFromClip * glm::dvec4(2.0 * (x + 0.5) / w - 1.0,
                                                        1.0 - 2.0 * (y + 0.5) / h, 1.0, 1.0);
      const glm::dvec3 d = glm::normalize(glm::dvec3(far) / far.w - eye);
      const glm::dvec3 c = environmentRadiance(scene, d);
      float* px = image.pixel(x, y);
      for (int k = 0; k < 3; ++k) px[k] = float(c[k]);
    }
}

} // namespace prtlight
