#include <prtlight/cpu_ref/renderer.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/gpu/shading.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/gpu/volume_texture.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>

#include "core/internal/parallel_for.hpp"
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

namespace prtlight::cpu_ref {

namespace {

constexpr int kSubpixelBits = 8; // llvmpipe's FIXED_ORDER
constexpr std::int64_t kOne = 1 << kSubpixelBits;
constexpr int kTileRows = 16;
// Guard band: window coordinates are clamped to +-2^20 pixels so fixed-point products fit int64.
constexpr float kGuardBand = float(1 << 20);

struct ClipVertex {
  glm::vec4 clip;
  glm::vec3 position, normal, radiance;
  glm::vec2 texcoord;
};

struct SetupTriangle {
  std::int64_t x[3], y[3]; // snapped window coordinates, y up (GL)
  float z[3];              // window depth
  float invW[3];
  glm::vec3 position[3], normal[3], radiance[3];
  glm::vec2 texcoord[3];
  bool textured;
  const Material* mask;              // the material where it has cut-outs, else null
  const Material* radiancePerAlbedo; // the material where the radiance is per unit albedo
  std::int64_t area;
  int minX, maxX, minY, maxY; // pixel bounds, y up
  int material;
};

ClipVertex lerp(const ClipVertex& a, const ClipVertex& b, float t) {
  return {a.clip + t * (b.clip - a.clip), a.position + t * (b.position - a.position),
          a.normal + t * (b.normal - a.normal), a.radiance + t * (b.radiance - a.radiance),
          a.texcoord + t * (b.texcoord - a.texcoord)};
}

// Sutherland-Hodgman against the near plane z >= -w (GL's clip volume).
std::vector<ClipVertex> clipNear(const ClipVertex (&tri)[3]) {
  std::vector<ClipVertex> out;
  for (int i = 0; i < 3; ++i) {
    const ClipVertex &a = tri[i], &b = tri[(i + 1) % 3];
    const float da = a.clip.z + a.clip.w, db = b.clip.z + b.clip.w;
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(lerp(a, b, da / (da - db)));
  }
  return out;
}

// An edge (a -> b) of a counter-clockwise triangle owns the pixel centres exactly on it when it is
// a left edge (going down, y up) or a horizontal top edge (going left).
bool ownsTies(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by) {
  return (by < ay) || (by == ay && bx < ax);
}

void setup(const ClipVertex (&v)[3], int width, int height, int material, bool textured,
           const Material* mask, const Material* radiancePerAlbedo, bool doubleSided,
           std::vector<SetupTriangle>& out) {
  SetupTriangle t{};
  for (int i = 0; i < 3; ++i) {
    const float invW = 1.0f / v[i].clip.w;
    const float nx = v[i].clip.x * invW, ny = v[i].clip.y * invW, nz = v[i].clip.z * invW;
    const float wx = std::clamp((nx + 1.0f) * 0.5f * float(width), -kGuardBand, kGuardBand);
    const float wy = std::clamp((ny + 1.0f) * 0.5f * float(height), -kGuardBand, kGuardBand);
    t.x[i] = std::llround(double(wx) * kOne);
    t.y[i] = std::llround(double(wy) * kOne);
    t.z[i] = (nz + 1.0f) * 0.5f;
    t.invW[i] = invW;
    t.position[i] = v[i].position;
    t.normal[i] = v[i].normal;
    t.radiance[i] = v[i].radiance;
    t.texcoord[i] = v[i].texcoord;
  }
  t.textured = textured;
  t.mask = mask;
  t.radiancePerAlbedo = radiancePerAlbedo;
  t.area = (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.x[2] - t.x[0]) * (t.y[1] - t.y[0]);
  if (t.area < 0 && doubleSided) { // drawn as GL draws it with culling off: reorder, same pixels
    std::swap(t.x[1], t.x[2]), std::swap(t.y[1], t.y[2]), std::swap(t.z[1], t.z[2]);
    std::swap(t.invW[1], t.invW[2]), std::swap(t.position[1], t.position[2]);
    std::swap(t.normal[1], t.normal[2]), std::swap(t.radiance[1], t.radiance[2]);
    std::swap(t.texcoord[1], t.texcoord[2]);
    t.area = -t.area;
  }
  if (t.area <= 0) return; // back-facing (clockwise) or degenerate: culled like glCullFace(GL_BACK)
  const auto [mnx, mxx] = std::minmax({t.x[0], t.x[1], t.x[2]});
  const auto [mny, mxy] = std::minmax({t.y[0], t.y[1], t.y[2]});
  // Pixels whose centre (p + 1/2) can lie inside.
  t.minX = int(std::max<std::int64_t>(0, (mnx - kOne / 2 + kOne - 1) >> kSubpixelBits));
  t.maxX = int(std::min<std::int64_t>(width - 1, (mxx - kOne / 2) >> kSubpixelBits));
  t.minY = int(std::max<std::int64_t>(0, (mny - kOne / 2 + kOne - 1) >> kSubpixelBits));
  t.maxY = int(std::min<std::int64_t>(height - 1, (mxy - kOne / 2) >> kSubpixelBits));
  if (t.minX > t.maxX || t.minY > t.maxY) return;
  t.material = material;
  out.push_back(t);
}

void rasterTile(const SetupTriangle& t, int y0, int y1, GBuffer& g) {
  const int lo = std::max(t.minY, y0), hi = std::min(t.maxY, y1 - 1);
  const std::int64_t area = t.area;
  for (int py = lo; py <= hi; ++py) {
    const std::int64_t cy = std::int64_t(py) * kOne + kOne / 2;
    for (int px = t.minX; px <= t.maxX; ++px) {
      const std::int64_t cx = std::int64_t(px) * kOne + kOne / 2;
      std::int64_t e[3];
      bool inside = true;
      for (int i = 0; i < 3 && inside; ++i) {
        const int a = (i + 1) % 3, b = (i + 2) % 3; // edge opposite vertex i
        e[i] = (t.x[b] - t.x[a]) * (cy - t.y[a]) - (t.y[b] - t.y[a]) * (cx - t.x[a]);
        inside = e[i] > 0 || (e[i] == 0 && ownsTies(t.x[a], t.y[a], t.x[b], t.y[b]));
      }
      if (!inside) continue;
      // Screen-space barycentrics; depth is linear in window space, attributes perspective-correct.
      const float l0 = float(double(e[0]) / double(area)), l1 = float(double(e[1]) / double(area));
      const float l2 = 1.0f - l0 - l1;
      const float z = l0 * t.z[0] + l1 * t.z[1] + l2 * t.z[2];
      if (!(z >= 0.0f && z <= 1.0f)) continue;
      const int row = g.height - 1 - py; // GBuffer rows start at the top
      const std::size_t k = std::size_t(row) * g.width + px;
      if (!(z < g.depth[k])) continue;
      const float p0 = l0 * t.invW[0], p1 = l1 * t.invW[1], p2 = l2 * t.invW[2];
      const float s = 1.0f / (p0 + p1 + p2);
      glm::vec2 texcoord(0.0f);
      float footprint = 0.0f;
      if (t.textured) {
        // The footprint a GPU's mip selection sees: how far uv moves to the next pixel centre in
        // x and in y (the triangle's plane extended), the larger of the two.
        auto uvAt = [&](std::int64_t x, std::int64_t y) {
          double b[3];
          for (int i = 0; i < 3; ++i) {
            const int a = (i + 1) % 3, c = (i + 2) % 3;
            b[i] = double((t.x[c] - t.x[a]) * (y - t.y[a]) - (t.y[c] - t.y[a]) * (x - t.x[a])) /
                   double(area) * t.invW[i];
          }
          const double sum = b[0] + b[1] + b[2];
          return (glm::dvec2(t.texcoord[0]) * b[0] + glm::dvec2(t.texcoord[1]) * b[1] +
                  glm::dvec2(t.texcoord[2]) * b[2]) /
                 sum;
        };
        const glm::dvec2 uv = uvAt(cx, cy);
        const double dx = glm::length(uvAt(cx + kOne, cy) - uv),
                     dy = glm::length(uvAt(cx, cy + kOne) - uv);
        texcoord = (p0 * s) * t.texcoord[0] + (p1 * s) * t.texcoord[1] + (p2 * s) * t.texcoord[2];
        footprint = std::isfinite(dx) && std::isfinite(dy) ? float(std::max(dx, dy)) : 0.0f;
      }
      // A cut-out fragment is discarded before it writes depth, as mesh_frag.glsl's discard.
      if (t.mask && t.mask->cutAt(texcoord, footprint)) continue;
      g.depth[k] = z;
      g.position[k] =
          (p0 * s) * t.position[0] + (p1 * s) * t.position[1] + (p2 * s) * t.position[2];
      g.normal[k] = (p0 * s) * t.normal[0] + (p1 * s) * t.normal[1] + (p2 * s) * t.normal[2];
      g.radiance[k] =
          (p0 * s) * t.radiance[0] + (p1 * s) * t.radiance[1] + (p2 * s) * t.radiance[2];
      if (t.radiancePerAlbedo) g.radiance[k] *= t.radiancePerAlbedo->albedoAt(texcoord, footprint);
      g.material[k] = t.material;
      g.texcoord[k] = texcoord;
      g.texcoordFootprint[k] = footprint;
    }
  }
}

} // namespace

GBuffer rasterize(const Scene& scene, int width, int height) {
  validateScene(scene);
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw Error("render size must be within 1..16384 per side");
  const glm::mat4 clipFromWorld = scene.camera.clipFromWorld(float(width) / float(height));
  std::vector<SetupTriangle> tris;
  for (const Mesh& m : scene.meshes) {
    const Material& material = scene.materials[std::size_t(m.material)];
    const Material* mask = material.alphaMask ? &material : nullptr;
    const Material* perAlbedo = m.vertexRadiancePerAlbedo ? &material : nullptr;
    std::vector<glm::vec4> clip(m.positions.size());
    for (std::size_t i = 0; i < clip.size(); ++i)
      clip[i] = clipFromWorld * glm::vec4(m.positions[i], 1.0f);
    for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
      ClipVertex v[3];
      for (int j = 0; j < 3; ++j) {
        const std::uint32_t idx = m.indices[i + j];
        v[j] = {clip[idx], m.positions[idx], m.normals[idx],
                m.vertexRadiance.empty() ? glm::vec3(0.0f) : m.vertexRadiance[idx],
                m.texcoords.empty() ? glm::vec2(0.0f) : m.texcoords[idx]};
      }
      const bool allInside =
          v[0].clip.z >= -v[0].clip.w && v[1].clip.z >= -v[1].clip.w && v[2].clip.z >= -v[2].clip.w;
      if (allInside) {
        setup(v, width, height, m.material, !m.texcoords.empty(), mask, perAlbedo,
              material.doubleSided, tris);
        continue;
      }
      const std::vector<ClipVertex> poly = clipNear(v);
      for (std::size_t j = 1; j + 1 < poly.size(); ++j) {
        const ClipVertex fan[3] = {poly[0], poly[j], poly[j + 1]};
        setup(fan, width, height, m.material, !m.texcoords.empty(), mask, perAlbedo,
              material.doubleSided, tris);
      }
    }
  }
  GBuffer g;
  g.width = width;
  g.height = height;
  const std::size_t n = std::size_t(width) * height;
  g.position.assign(n, glm::vec3(0.0f));
  g.normal.assign(n, glm::vec3(0.0f));
  g.radiance.assign(n, glm::vec3(0.0f));
  g.material.assign(n, -1);
  g.texcoord.assign(n, glm::vec2(0.0f));
  g.texcoordFootprint.assign(n, 0.0f);
  g.depth.assign(n, 1.0f);
  // Tiles of rows (in GL's y-up pixel rows); each pixel belongs to one tile, so triangles are
  // drawn in submission order per pixel, as GL does, on any thread count.
  const int tiles = (height + kTileRows - 1) / kTileRows;
  detail::parallelFor(0, tiles, [&](int tile) {
    const int y0 = tile * kTileRows, y1 = std::min(height, y0 + kTileRows);
    for (const SetupTriangle& t : tris)
      if (t.maxY >= y0 && t.minY < y1) rasterTile(t, y0, y1, g);
  });
  return g;
}

Image shade(const Scene& scene, const ShadingBlocks& blocks, const GBuffer& g) {
  Image img(g.width, g.height);
  std::optional<VolumeTexture> volume;
  if (scene.lightingVolume) volume = packVolumeTexture(*scene.lightingVolume, scene.shOrder);
  const int order = scene.shOrder;
  constexpr float kInvPi = float(1.0 / std::numbers::pi);
  detail::parallelFor(0, g.height, [&](int row) {
    for (int x = 0; x < g.width; ++x) {
      const std::size_t k = std::size_t(row) * g.width + x;
      if (g.material[k] < 0) continue;
      // Mirrors mesh_frag.glsl's main().
      const Material& material = scene.materials[g.material[k]];
      glm::vec3 n = glm::normalize(g.normal[k]);
      const glm::vec3 p = g.position[k];
      if (material.doubleSided && glm::dot(n, scene.camera.position - p) < 0.0f) n = -n;
      const glm::vec3 e = shadeEnvironment(order, blocks.environment, n) +
                          shadeSphericalLights(order, blocks.lights, p, n) +
                          shadeProbeSamples(order, blocks.probes, p, n) +
                          (volume ? shadeVolumeTexture(*volume, p, n) : glm::vec3(0.0f));
      const glm::vec3 albedo = material.albedoAt(g.texcoord[k], g.texcoordFootprint[k]);
      const glm::vec3 c = albedo * kInvPi * e + g.radiance[k] +
                          material.emissionAt(g.texcoord[k], g.texcoordFootprint[k]);
      float* out = img.pixel(x, row);
      out[0] = c.x, out[1] = c.y, out[2] = c.z;
    }
  });
  return img;
}

Image render(const Scene& scene, int width, int height) {
  const ShadingBlocks blocks = makeShadingBlocks(scene);
  return shade(scene, blocks, rasterize(scene, width, height));
}

} // namespace prtlight::cpu_ref
