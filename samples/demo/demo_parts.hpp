#pragma once
// Pieces the demo's two runs share (docs/demo.md): the main job's figure (demo.cpp) and its time
// of day (time_of_day.cpp).
#include <chrono>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <prtlight/core/image.hpp>
#include <prtlight/scene/scene.hpp>
#include <prtlight/volume/volume.hpp>

struct ImGuiContext;
struct ImFont;

namespace prtlight::demo {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point since);

// A 4 x 2.5 x 4 room, faces towards the inside, with a 1.6 x 1.6 skylight in the ceiling; each of
// its 9 quads split into cells x cells (per-vertex transfer needs vertices to interpolate).
Mesh room(int cells = 1);
// The bunny scaled to `height`, standing on the floor at the origin.
Mesh bunny(float height);

// The demo's scene: the bunny (mesh 0, material 0) in the room (mesh 1, material 1), two small
// spherical lights, the sky map's order-5 SH and the map itself as the environment's source (for
// the reference renderer; the bake and the renderers use the SH).
Scene demoScene(const std::string& skyPath);
// The room's probe grid: 8 x 6 x 8 probes, order 3, spacing about 0.54 x 0.47 x 0.54.
VolumeGrid demoGrid();
// What is drawn: the bunny alone (lit by probe samples), and the demo's camera.
Scene demoView(const Scene& scene);

// Luminance-weighted relative RMS over the pixels the bunny covers.
double relativeRms(const Image& a, const Image& truth, const std::vector<int>& material);
Image scaled(const Image& img, float k);
std::string percent(double fraction);
// Panels of one size side by side (or stacked, `vertical`) with a 4-pixel gap, for docs/.
Image strip(const std::vector<Image>& panels, bool vertical = false);
// The exposure that maps the 99th-percentile luminance of `img` (over the pixels whose `material`
// is >= 0, when given) to 0.9.
float exposureFor(const Image& img, const std::vector<int>* material = nullptr);
// A probe sample looked up in the volume at p, with its gradient or a zero one.
ProbeSampleSource sampleAt(const RadianceVolume& v, const glm::vec3& p, bool withGradient);

// Captions inside the figure's panels, in Dear ImGui's built-in font (ProggyClean, rasterised on
// the CPU by its font atlas): no GL, no font file, nothing beyond a dependency the viewer uses.
class Captions {
public:
  Captions();
  ~Captions();
  Captions(const Captions&) = delete;
  Captions& operator=(const Captions&) = delete;
  // White text on a darkened band across the panel's top, as large as fits (1 to 3 image pixels
  // per font pixel).
  void draw(Image& img, const std::string& text) const;

private:
  ImGuiContext* context_;
  ImFont* font_ = nullptr;
  unsigned char* atlas_ = nullptr;
  int atlasWidth_ = 0, atlasHeight_ = 0;
};

} // namespace prtlight::demo
