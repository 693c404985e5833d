// The seed's "Varying Lighting" figure with self-shadowing (issue 18, docs/relighting.md): a
// dynamic bunny in the room with a skylight, lit by probe samples looked up in the room's relit
// transfer volume and extrapolated per vertex with their gradients (Annen04), through the bunny's
// own interreflected SH transfer vectors (Sloan et al. 2002), so it shadows and lights itself.
// One sample at the bunny's centre, the same with its gradient, eight at its bounding-box corners
// blended trilinearly, eight with (half) gradients, and, for contrast, eight with gradients without
// the transfer (unshadowed irradiance); each against the reference renderer in full mode with the
// bunny in the scene (3 reflections, 2,048 estimates per pixel at cpu_ref's G-buffer points).
// Prints CSV (image, relative RMS, noise removed); writes OUT/self_shadow.png.
// Usage: prtlight_self_shadow_report [OUT] > docs/data/self_shadow.csv (a few minutes).
#include <prtlight/bake/bake.hpp>
#include <prtlight/bake/transfer.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/testing/fixtures.hpp>
#include <prtlight/volume/transfer_volume.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>

#include "core/internal/parallel_for.hpp"

using namespace prtlight;

namespace {

// The probe's SH (order 3, RGB) and gradient at q from the volume: lookup and lookupGradient.
struct Sample {
  glm::dvec3 at;
  std::vector<float> sh, gradient; // [coeff][rgb], [axis][coeff][rgb]
};
Sample sampleAt(const RadianceVolume& v, const glm::dvec3& q) {
  Sample s{q, std::vector<float>(27), std::vector<float>(81)};
  lookup(v.view(), q, LookupOptions{}, s.sh.data());
  lookupGradient(v.view(), q, s.gradient.data());
  return s;
}

// Radiance SH at x from a sample, extrapolated along `gradientWeight` times its gradient, times
// weight, into out.
void addExtrapolated(const Sample& s, const glm::dvec3& x, double gradientWeight, double weight,
                     std::array<glm::dvec3, 9>& out) {
  const glm::dvec3 d = x - s.at;
  for (int i = 0; i < 9; ++i)
    for (int c = 0; c < 3; ++c) {
      double l = s.sh[std::size_t(3 * i + c)];
      for (int a = 0; a < 3; ++a)
        l += gradientWeight * s.gradient[std::size_t((a * 9 + i) * 3 + c)] * d[a];
      out[std::size_t(i)][c] += weight * l;
    }
}

} // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "out/self_shadow";
  std::filesystem::create_directories(out);
  Scene room = testing::roomWithSkylight(0.35f);
  room.meshes.pop_back(); // the block: the bunny stands in its place
  room.environment =
      discLight(3, glm::normalize(glm::dvec3(0.15, 1.0, 0.1)), 0.3, glm::dvec3(30, 27, 22));
  room.environment += ambientLight(3, glm::dvec3(0.5, 0.7, 1.0));
  // The bunny, 0.8 high, on the floor under the skylight.
  Mesh bunny = io::loadScene(PRTLIGHT_BENCH_SCENES "/bunny.json").meshes[0];
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : bunny.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const float scale = 0.8f / (hi.y - lo.y);
  const glm::vec3 place(-0.1f, 0.0f, -0.2f);
  for (auto& p : bunny.positions)
    p = place + scale * (p - glm::vec3(0.5f * (lo.x + hi.x), lo.y, 0.5f * (lo.z + hi.z)));
  lo = glm::vec3(1e30f), hi = glm::vec3(-1e30f);
  for (const auto& p : bunny.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const float rho = 0.75f;
  bunny.material = int(room.materials.size());
  room.materials.push_back({"bunny", glm::vec3(rho)});

  // The fixed room's transfer volume, relit under this sky (the bunny is not in it: it moves).
  bake::BakeSettings settings;
  settings.grid.boundsMin = {-0.9, 0.1, -0.9};
  settings.grid.boundsMax = {0.9, 1.9, 0.9};
  settings.grid.dims = {5, 5, 5};
  settings.grid.order = 3;
  settings.faceSize = 16;
  settings.bounces = 2;
  settings.analyticGradients = true;
  RadianceVolume relit = relight(bake::bakeTransferVolume(room, settings, 3), room.environment);
  limitGradients(relit);

  // The bunny's own transfer: its self-shadowing and one interreflection.
  Scene bunnyAlone;
  bunnyAlone.meshes = {bunny};
  bunnyAlone.meshes[0].material = 0;
  const bake::RayScene bunnyRays(bunnyAlone);
  bake::TransferSettings ts;
  ts.shOrder = 3;
  ts.faceSize = 32;
  ts.haar = false;
  ts.bounces = 1;
  ts.albedo = rho;
  ts.triangles = &bunny.indices;
  const bake::VertexTransfer transfer =
      bake::computeTransfer(bunnyRays, bunny.positions, bunny.normals, ts);
  const std::size_t nv = bunny.positions.size();

  const glm::dvec3 centre = 0.5 * (glm::dvec3(lo) + glm::dvec3(hi));
  const Sample one = sampleAt(relit, centre);
  std::vector<Sample> corners;
  for (int c = 0; c < 8; ++c)
    corners.push_back(
        sampleAt(relit, glm::dvec3(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z)));
  // Exit radiance per vertex: albedo/pi sum_i l_i(x) t_i(x), or without transfer albedo/pi E(n).
  enum Lighting { One, OneGradient, Eight, EightGradient, EightGradientUnshadowed };
  auto vertexRadiance = [&](Lighting mode) {
    std::vector<glm::vec3> radiance(nv);
    detail::parallelFor(std::size_t(0), nv, [&](std::size_t v) {
      const glm::dvec3 x(bunny.positions[v]);
      std::array<glm::dvec3, 9> l{};
      if (mode == One || mode == OneGradient) {
        addExtrapolated(one, x, mode == OneGradient ? 1.0 : 0.0, 1.0, l); // a Taylor step
      } else {
        const glm::dvec3 t = (x - glm::dvec3(lo)) / (glm::dvec3(hi) - glm::dvec3(lo));
        for (int c = 0; c < 8; ++c) {
          const double w =
              (c & 1 ? t.x : 1 - t.x) * (c & 2 ? t.y : 1 - t.y) * (c & 4 ? t.z : 1 - t.z);
          // A blend of extrapolations: half the gradient (volume.hpp, kGradientBlendWeight).
          addExtrapolated(corners[std::size_t(c)], x, mode != Eight ? kGradientBlendWeight : 0.0, w,
                          l);
        }
      }
      glm::dvec3 e(0.0);
      if (mode == EightGradientUnshadowed) {
        ShRgb sh(3);
        for (int i = 0; i < 9; ++i) sh.coeffs[std::size_t(i)] = l[std::size_t(i)];
        e = evalIrradiance(sh, glm::normalize(glm::dvec3(bunny.normals[v])));
      } else {
        for (int i = 0; i < 9; ++i)
          e += l[std::size_t(i)] * double(transfer.sh[std::size_t(i) * nv + v]);
      }
      radiance[v] = glm::vec3(glm::max(e, glm::dvec3(0.0)) * double(rho) / std::numbers::pi);
    });
    return radiance;
  };

  Scene view;
  view.meshes = {bunny};
  view.meshes[0].material = 0;
  view.materials = {{"bunny", glm::vec3(rho)}};
  view.camera.position = {0.55f, 0.75f, 0.95f};
  view.camera.target = glm::vec3(centre);
  view.camera.fovYDegrees = 50.0f;
  const int size = 160;
  const cpu_ref::GBuffer gb = cpu_ref::rasterize(view, size, size);

  // Ground truth: the room with the bunny in it, at the G-buffer's points.
  Scene full = room;
  full.meshes.push_back(bunny);
  reference::Settings rs;
  rs.mode = reference::Mode::Full;
  rs.bounces = settings.bounces + 1;
  const reference::Renderer truthRenderer(full, rs);
  Image truth(size, size), noise(size, size);
  detail::parallelFor(0, size, [&](int y) {
    for (int x = 0; x < size; ++x) {
      const std::size_t i = std::size_t(y) * size + x;
      if (gb.material[i] < 0) continue;
      const auto e = truthRenderer.irradiance(
          glm::dvec3(gb.position[i]), glm::normalize(glm::dvec3(gb.normal[i])), 2048, i + 1);
      for (int c = 0; c < 3; ++c) {
        truth.rgb[3 * i + c] = float(rho / std::numbers::pi * e.value[c]);
        noise.rgb[3 * i + c] = float(rho / std::numbers::pi * e.standardError[c]);
      }
    }
  });
  std::vector<float> lum;
  for (std::size_t i = 0; i < gb.material.size(); ++i)
    if (gb.material[i] >= 0) lum.push_back(truth.rgb[3 * i + 1]);
  std::nth_element(lum.begin(), lum.begin() + lum.size() / 2, lum.end());
  const float exposure = 0.25f / std::max(1e-6f, lum[lum.size() / 2]); // the median at 0.25

  const char* names[] = {"one_sample", "one_sample_gradient", "eight_samples",
                         "eight_samples_gradients", "eight_gradients_unshadowed"};
  std::vector<Image> panels;
  std::printf("image,relative_rms_without_noise,mean_ratio\n");
  for (int m = 0; m < 5; ++m) {
    view.meshes[0].vertexRadiance = vertexRadiance(Lighting(m));
    Image img(size, size);
    const cpu_ref::GBuffer lit = cpu_ref::rasterize(view, size, size);
    double sq = 0, st = 0, n2 = 0, sg = 0, sum = 0;
    for (std::size_t i = 0; i < gb.material.size(); ++i) {
      if (gb.material[i] < 0) continue;
      for (int c = 0; c < 3; ++c) {
        const double g = lit.radiance[i][c], t = truth.rgb[3 * i + c];
        img.rgb[3 * i + c] = float(g);
        sq += (g - t) * (g - t);
        st += t * t;
        n2 += double(noise.rgb[3 * i + c]) * noise.rgb[3 * i + c];
        sg += g;
        sum += t;
      }
    }
    std::printf("%s,%.4f,%.4f\n", names[m], std::sqrt(std::max(0.0, sq - n2) / st), sg / sum);
    panels.push_back(img);
  }
  double n2 = 0, st = 0;
  for (std::size_t i = 0; i < truth.rgb.size(); ++i)
    n2 += double(noise.rgb[i]) * noise.rgb[i], st += double(truth.rgb[i]) * truth.rgb[i];
  std::printf("reference_noise,%.4f,1\n", std::sqrt(n2 / st));
  panels.push_back(truth);
  Image strip(int(panels.size()) * (size + 4) - 4, size);
  std::fill(strip.rgb.begin(), strip.rgb.end(), 1.0f);
  for (std::size_t k = 0; k < panels.size(); ++k)
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x)
        for (int c = 0; c < 3; ++c)
          strip.pixel(int(k) * (size + 4) + x, y)[c] = exposure * panels[k].pixel(x, y)[c];
  io::saveImage((out / "self_shadow.png").string(), strip);
}
