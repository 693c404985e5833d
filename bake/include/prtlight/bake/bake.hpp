#pragma once
// Baking radiance volumes on the CPU by ray casting with Embree: incident radiance at a point is
// projected over the texels of a virtual cube (exact solid angles), the same texels a GL capture
// renders. Spherical lights are geometry of the light transport: each enters as its exact cap SH
// minus the share of its stratified cap directions whose shadow rays are blocked (partial
// visibility exact to within that quadrature), and a texel ray that meets a light sees neither
// the sky nor the surface behind it. The environment (bakeEnvironment: the scene file's sky at
// order 8) is seen where rays escape.
// Surfaces are black at 0 bounces; from 1 bounce on they carry albedo/pi times their direct light
// with visibility: cosine rays to the sky and cap rays to every light, blocked by the scene.
#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include <prtlight/scene/scene.hpp>
#include <prtlight/sh/coeffs.hpp>
#include <prtlight/volume/transfer_volume.hpp>
#include <prtlight/volume/volume.hpp>

namespace prtlight::bake {

struct BakeSettings {
  VolumeGrid grid;
  int faceSize = 32; // virtual cube face resolution per probe
  // 0: one ray through each texel's centre (a GL capture's quadrature); k >= 1: k jittered rays
  // per texel (stratified on a sqrt(k) x sqrt(k) grid when k is a square), each weighed by the
  // solid angle it stands for (unbiased: no silhouette aliasing, a little noise instead).
  int raysPerTexel = 4;
  // Shadow rays per spherical light at each probe (a spherical Fibonacci lattice over its cap).
  int lightSamples = 256;
  // Per surface hit at a bounce: cosine rays to the sky and cap rays per light (stratified, with a
  // per-hit random rotation). Their noise averages out over the probe's 6 faceSize^2 texels.
  int bounceSkySamples = 4;
  int bounceLightSamples = 4;
  // 0: emitters and sky only; 1: surfaces lit directly; N > 1 (bakeVolume only, up to 16): later
  // bounces iterate through the volume, each pass lighting surfaces with the previous pass's
  // surface-only irradiance looked up at the hit point (clamped to the volume's box).
  int bounces = 0;
  // Used by the passes of a multi-bounce bake: the incident radiance that comes from surfaces
  // (the previous pass minus emitters and sky), added to the direct light at each hit.
  const RadianceVolume* indirect = nullptr;
  // Emissive materials (Material::emission) are seen by the probes at every bounce count; false
  // hides them (pass 0 of a multi-bounce bake: sky and spherical lights only). Light from
  // emissive surfaces reaches other surfaces from 2 bounces on, through the volume.
  bool surfaceEmission = true;
  // Gradients: none here (the caller may take them from neighbouring probes, as `prtlight bake`
  // does), or central differences of extra captures at p +- captureStep along each axis.
  bool gradientsFromCaptures = false;
  double captureStep = 0.01;
  // Or analytic gradients (Annen04, orders 1..5): each texel's hit distance and normal give the
  // gradient of its surface's contribution, -grad_p of y_i(s/|s|) (-n.s)/|s|^3 L dA with s = x - p
  // (the seed's formula), spherical lights their closed form (sphereLightGradient) scaled by
  // their visible fraction, the environment at infinity zero. Known limit: occlusion boundaries
  // (a surface sliding behind another, or a skylight's edge across the sky, as p moves) are
  // ignored; limitGradients (volume.hpp) keeps their overshoot in range.
  bool analyticGradients = false;
  // What the volume holds (volume.hpp): everything; the sky and the bounces without the direct
  // light of the spherical lights and of the sky's disc and directional terms; or the bounces
  // alone. A light marked inProbes = false is left out of the direct part in every case. The
  // bounces always carry all the light. Transfer bakes too: their relit volumes record the same
  // content, the relight's whole sky (a folded sun included) counting as the sky.
  VolumeContent content = VolumeContent::Everything;
  // A probe is invalid (inside geometry) when more than this fraction of its rays hit back faces.
  double invalidBackFaceFraction = 0.25;
  // Distance recorded for rays that escape, in the depth moments; <= 0: twice the grid's diagonal.
  double maxDepth = 0.0;
};

// Triangles of a scene in an Embree BVH (one device, one committed scene). Cut-outs
// (Material::alphaMask) let rays through; their test reads the scene, which must outlive this.
class RayScene {
public:
  struct Impl;
  explicit RayScene(const Scene& scene);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  struct Hit {
    bool hit = false;
    bool backFace = false; // hit from behind, on a mesh that is not double-sided
    float distance = 0.0f;
    glm::vec3 normal{0.0f}; // unit geometric normal, facing the ray origin's side of the front face
    int material = 0;
    int mesh = 0;       // index into Scene::meshes
    int triangle = 0;   // index into that mesh's triangles (indices / 3)
    float u = 0, v = 0; // barycentrics: the hit is (1 - u - v) p0 + u p1 + v p2
  };
  Hit intersect(const glm::vec3& origin, const glm::vec3& dir, float maxDistance) const;
  bool occluded(const glm::vec3& origin, const glm::vec3& dir, float maxDistance) const;

private:
  std::unique_ptr<Impl> impl_;
};

struct ProbeResult {
  ShRgb radiance;
  std::array<ShRgb, 3> gradient; // d/dx, d/dy, d/dz when settings.analyticGradients
  // Per cube face (+X, -X, +Y, -Y, +Z, -Z): mean and mean square of the texels' hit distances,
  // escaping rays counted at settings.maxDepth (RadianceVolume::depth, DDGI-style visibility).
  std::array<float, 12> depth{};
  double backFaceFraction = 0.0;
};

// Spherical light `index`'s incident radiance SH at p with its visibility: the exact cap
// (sphereLight) minus y(w) L Omega/N for each of N cap directions (a spherical Fibonacci lattice)
// whose shadow ray meets the scene's geometry or another light. `visibleFraction` gets the
// unblocked share, and `unblocked` (if given) the unblocked directions, each standing for
// `weight` = the cap's solid angle / N. What the bake uses for every light; moving lights
// (moving_lights.hpp) too.
struct CapSamples {
  std::vector<glm::dvec3> directions;
  double weight = 0.0;
};
ShRgb visibleSphereLight(const RayScene& rays, const Scene& scene, int index, const glm::dvec3& p,
                         int order, int samples, double& visibleFraction,
                         CapSamples* unblocked = nullptr);

// The probe at p. Deterministic.
ProbeResult incidentRadiance(const RayScene& rays, const Scene& scene, const glm::dvec3& p,
                             int order, const BakeSettings& settings);

// Ground truth for lookups and renders: irradiance at surface point x with normal n, by dense
// ray casting rather than SH. Cosine-weighted stratified hemisphere rays see the environment SH
// and (at settings.bounces = 1) surfaces with the bake's one-bounce radiance; spherical lights are
// sampled in their cones with a shadow ray each (exact partial occlusion). It shares the bake's
// transport model; the independent ground truth is prtlight::reference.
glm::dvec3 irradianceByRayCasting(const RayScene& rays, const Scene& scene, const glm::dvec3& x,
                                  const glm::dvec3& n, const BakeSettings& settings,
                                  int hemisphereSamples = 1024, int lightSamples = 256);

// The record of a bake of `scene` with `settings` (volume.hpp), as bakeVolume stores it.
BakeRecord bakeRecord(const Scene& scene, const BakeSettings& settings);

// Bakes probes [probeBegin, probeEnd) of settings.grid (others stay zero); multithreaded over
// probes, deterministic. `progress(done, total)` is called from the calling thread.
RadianceVolume bakeVolume(const Scene& scene, const BakeSettings& settings, std::size_t probeBegin,
                          std::size_t probeEnd,
                          const std::function<void(std::size_t, std::size_t)>& progress = {});

// The transfer volume (transfer_volume.hpp) of `scene` for skies of SH order `skyOrder`, with
// every setting of bakeVolume honoured (bounces, samples, analytic or capture gradients). The
// bake is linear in the sky and its random streams do not depend on it, so it is baked column by
// column: k from the scene with its sky taken out, T's column j from the scene lit by y_j alone
// (lights and emission off, the lights' spheres still in the way). scene.environment is ignored.
// Cost: skyOrder^2 + 1 radiance bakes. Without analytic or capture gradients the volume has none;
// gradientsFromNeighbours on the relit volume gives what a neighbours bake gives (it is linear).
// `progress(done, total)` as for bakeVolume. The whole grid, or probes [probeBegin, probeEnd)
// (the others stay zero and invalid; a shard or a checkpoint piece).
TransferVolume
bakeTransferVolume(const Scene& scene, const BakeSettings& settings, int skyOrder,
                   const std::function<void(std::size_t, std::size_t)>& progress = {});
TransferVolume
bakeTransferVolume(const Scene& scene, const BakeSettings& settings, int skyOrder,
                   std::size_t probeBegin, std::size_t probeEnd,
                   const std::function<void(std::size_t, std::size_t)>& progress = {});

} // namespace prtlight::bake
