// Pieces the demo's two runs share (docs/demo.md): its scene, the error measure, panels with
// captions, probe samples from a volume.
#include "demo_parts.hpp"

#include <prtlight/io/image_io.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/lighting/envmap.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <glm/geometric.hpp>
#include <imgui.h>

namespace prtlight::demo {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

namespace {

// One quad as cells x cells pairs of counter-clockwise triangles (front face towards a x b).
void addQuad(Mesh& m, const glm::vec3& corner, const glm::vec3& a, const glm::vec3& b, int cells) {
  const auto base = std::uint32_t(m.positions.size());
  const glm::vec3 n = glm::normalize(glm::cross(a, b));
  const float step = 1.0f / float(cells);
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      m.positions.push_back(corner + float(i) * step * a + float(j) * step * b);
      m.normals.push_back(n);
    }
  const auto row = std::uint32_t(cells + 1);
  for (std::uint32_t j = 0; j < std::uint32_t(cells); ++j)
    for (std::uint32_t i = 0; i < std::uint32_t(cells); ++i) {
      const std::uint32_t v = base + j * row + i;
      m.indices.insert(m.indices.end(), {v, v + 1, v + row + 1, v, v + row + 1, v + row});
    }
}

} // namespace

Mesh room(int cells) {
  Mesh m;
  const float s = 2.0f, h = 2.5f, w = 0.8f;
  addQuad(m, {-s, 0, -s}, {0, 0, 2 * s}, {2 * s, 0, 0}, cells); // floor, normal +y
  addQuad(m, {-s, 0, -s}, {2 * s, 0, 0}, {0, h, 0}, cells);     // z = -s wall, normal +z
  addQuad(m, {s, 0, s}, {-2 * s, 0, 0}, {0, h, 0}, cells);      // z = +s wall, normal -z
  addQuad(m, {-s, 0, s}, {0, 0, -2 * s}, {0, h, 0}, cells);     // x = -s wall, normal +x
  addQuad(m, {s, 0, -s}, {0, 0, 2 * s}, {0, h, 0}, cells);      // x = +s wall, normal -x
  // Ceiling (normal -y) around the opening |x|, |z| < w.
  addQuad(m, {-s, h, -s}, {2 * s, 0, 0}, {0, 0, s - w}, cells);
  addQuad(m, {-s, h, w}, {2 * s, 0, 0}, {0, 0, s - w}, cells);
  addQuad(m, {-s, h, -w}, {s - w, 0, 0}, {0, 0, 2 * w}, cells);
  addQuad(m, {w, h, -w}, {s - w, 0, 0}, {0, 0, 2 * w}, cells);
  m.material = 1;
  return m;
}

Mesh bunny(float height) {
  Mesh m = io::loadObj("/usr/share/glmark2/models/bunny.obj");
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const float scale = height / (hi.y - lo.y);
  const glm::vec3 base((lo.x + hi.x) / 2, lo.y, (lo.z + hi.z) / 2);
  for (auto& p : m.positions) p = (p - base) * scale;
  m.material = 0;
  return m;
}

double relativeRms(const Image& a, const Image& truth, const std::vector<int>& material) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < material.size(); ++i) {
    if (material[i] < 0) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgb[3 * i + c]) - truth.rgb[3 * i + c];
      num += d * d;
      den += double(truth.rgb[3 * i + c]) * truth.rgb[3 * i + c];
    }
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

Image scaled(const Image& img, float k) {
  Image out = img;
  for (float& v : out.rgb) v *= k;
  return out;
}

Captions::Captions() : context_(ImGui::CreateContext()) {
  font_ = ImGui::GetIO().Fonts->AddFontDefault();
  ImGui::GetIO().Fonts->GetTexDataAsAlpha8(&atlas_, &atlasWidth_, &atlasHeight_);
}

Captions::~Captions() {
  ImGui::DestroyContext(context_);
}

void Captions::draw(Image& img, const std::string& text) const {
  float width = 0.0f;
  for (char ch : text)
    if (const ImFontGlyph* g = font_->FindGlyph(ImWchar((unsigned char)ch))) width += g->AdvanceX;
  const int scale = std::clamp(int(float(img.width - 8) / std::max(width, 1.0f)), 1, 3);
  const int band = int(font_->FontSize * float(scale)) + 2 * scale;
  for (int y = 0; y < std::min(band, img.height); ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] *= 0.25f;
  float pen = float(2 * scale);
  for (char ch : text) {
    const ImFontGlyph* g = font_->FindGlyph(ImWchar((unsigned char)ch));
    if (!g) continue;
    const int u0 = int(g->U0 * float(atlasWidth_)), v0 = int(g->V0 * float(atlasHeight_));
    const int gw = int(g->X1 - g->X0), gh = int(g->Y1 - g->Y0);
    for (int j = 0; j < gh * scale; ++j)
      for (int i = 0; i < gw * scale; ++i) {
        const int x = int(pen + g->X0 * float(scale)) + i,
                  y = scale + int(g->Y0 * float(scale)) + j;
        if (x < 0 || y < 0 || x >= img.width || y >= img.height) continue;
        const float a = atlas_[(v0 + j / scale) * atlasWidth_ + u0 + i / scale] / 255.0f;
        for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] += a * (1.0f - img.pixel(x, y)[c]);
      }
    pen += g->AdvanceX * float(scale);
  }
}

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * fraction);
  return text;
}

Image strip(const std::vector<Image>& panels, bool vertical) {
  const int gap = 4, w = panels[0].width, h = panels[0].height, n = int(panels.size());
  Image out(vertical ? w : n * (w + gap) - gap, vertical ? n * (h + gap) - gap : h);
  std::fill(out.rgb.begin(), out.rgb.end(), 1.0f);
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < h; ++y)
      std::copy(panels[k].pixel(0, y), panels[k].pixel(0, y) + 3 * w,
                vertical ? out.pixel(0, k * (h + gap) + y) : out.pixel(k * (w + gap), y));
  return out;
}

float exposureFor(const Image& img, const std::vector<int>* material) {
  std::vector<float> lum;
  for (std::size_t i = 0; i < img.rgb.size() / 3; ++i)
    if (!material || (*material)[i] >= 0)
      lum.push_back(0.2126f * img.rgb[3 * i] + 0.7152f * img.rgb[3 * i + 1] +
                    0.0722f * img.rgb[3 * i + 2]);
  if (lum.empty()) return 1.0f;
  std::nth_element(lum.begin(), lum.begin() + lum.size() * 99 / 100, lum.end());
  return 0.9f / std::max(1e-6f, lum[lum.size() * 99 / 100]);
}

Scene demoScene(const std::string& skyPath) {
  Scene scene;
  scene.shOrder = 3;
  scene.materials = {Material{"bunny", glm::vec3(0.8f)},
                     Material{"room", glm::vec3(0.6f, 0.55f, 0.5f)}};
  scene.meshes = {bunny(0.8f), room()};
  scene.sphericalLights = {
      // Between grid probes (spacing about 0.54 x 0.47 x 0.54), as lights usually are.
      {glm::vec3(0.55f, 0.28f, 0.55f), 0.08f, glm::vec3(90.0f, 55.0f, 25.0f), false},
      {glm::vec3(-0.55f, 0.75f, -0.55f), 0.1f, glm::vec3(15.0f, 25.0f, 60.0f), false}};
  const auto skyMap = std::make_shared<const Image>(io::loadImage(skyPath));
  scene.environment = projectLatLong(*skyMap, 5);
  EnvironmentSource skySource;
  skySource.kind = EnvironmentSource::Kind::LatLongMap;
  skySource.latLong = skyMap;
  scene.environmentSources = {skySource};
  return scene;
}

VolumeGrid demoGrid() {
  VolumeGrid grid;
  grid.boundsMin = {-1.9, 0.05, -1.9};
  grid.boundsMax = {1.9, 2.4, 1.9};
  grid.dims = {8, 6, 8};
  grid.order = 3;
  return grid;
}

Scene demoView(const Scene& scene) {
  Scene view;
  view.shOrder = 3;
  view.materials = scene.materials;
  view.meshes = {scene.meshes[0]};
  view.camera.position = {0.35f, 0.75f, 1.6f};
  view.camera.target = {0.0f, 0.36f, 0.0f};
  view.camera.fovYDegrees = 35.0f;
  return view;
}

ProbeSampleSource sampleAt(const RadianceVolume& v, const glm::vec3& p, bool withGradient) {
  const std::size_t n = v.coeffsPerProbe();
  ProbeSampleSource s;
  s.position = p;
  s.radiance = lookup(v, glm::dvec3(p));
  s.gradient.assign(3 * n, glm::dvec3(0.0)); // zero: no extrapolation
  if (withGradient) {
    std::vector<float> g(3 * n * 3);
    lookupGradient(v.view(), glm::dvec3(p), g.data());
    for (std::size_t i = 0; i < n; ++i)
      for (int axis = 0; axis < 3; ++axis)
        s.gradient[3 * i + axis] =
            glm::dvec3(g[(axis * n + i) * 3], g[(axis * n + i) * 3 + 1], g[(axis * n + i) * 3 + 2]);
  }
  return s;
}

} // namespace prtlight::demo
