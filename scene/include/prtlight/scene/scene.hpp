#pragma once
// A fixed scene to render: meshes with normals, texture coordinates and per-material albedo
// (optionally textured), a camera, spherical lights, environment SH and per-object probe samples.
// GL-free; gl/ and cpu_ref/ both draw it.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <prtlight/core/image.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/scene/texture.hpp>
#include <prtlight/sh/coeffs.hpp>
#include <prtlight/volume/volume.hpp>

namespace prtlight {

struct Mesh {
  std::vector<glm::vec3> positions, normals; // one normal per position
  std::vector<std::uint32_t> indices;        // triangles, counter-clockwise front faces
  // One per position where the material has a texture (the texture coordinates it uses, any
  // transform applied), else empty.
  std::vector<glm::vec2> texcoords;
  int material = 0;
  // Optional precomputed exit radiance per vertex (linear RGB), added to the shaded colour and
  // interpolated like the normals: relit colours from transfer vectors (bake/transfer.hpp).
  std::vector<glm::vec3> vertexRadiance;
  // true: vertexRadiance is the exit radiance per unit albedo (E / pi of a transfer relight), which
  // the renderers multiply by the material's albedo where they shade, its texture included, so
  // relit textured surfaces keep their texels.
  bool vertexRadiancePerAlbedo = false;
  std::string name; // for messages: the scene file's entry and file, e.g. meshes[0] (room.obj)
};

struct Material {
  Material() = default;
  Material(std::string materialName, glm::vec3 diffuseAlbedo, glm::vec3 emitted = glm::vec3(0.0f))
      : name(std::move(materialName)), albedo(diffuseAlbedo), emission(emitted) {}
  std::string name;
  glm::vec3 albedo{0.8f}; // times the texture's RGB where there is one (glTF's baseColorFactor)
  glm::vec3 emission{
      0.0f}; // emitted radiance (uniform, both sides seen from the front): an area light
  std::shared_ptr<const Texture> albedoTexture; // null: albedo alone
  // Times `emission` (glTF emissiveTexture); it reads the mesh's one texture coordinate set.
  std::shared_ptr<const Texture> emissionTexture;
  // Cut-outs (glTF alphaMode MASK): where alpha = `alpha` x the texture's alpha is below
  // alphaCutoff the surface is not there, for rays, light and the rasterisers alike.
  bool alphaMask = false;
  float alpha = 1.0f, alphaCutoff = 0.5f;
  // Both sides are the surface (glTF doubleSided): rasterisers draw its back faces, shading the
  // side that faces the eye, and the bake's rays take a hit from behind as a hit, not as the
  // inside of a solid (an invalid probe's evidence).
  bool doubleSided = false;
  // The diffuse albedo at texture coordinates uv, averaged over a footprint of that many uv units
  // (Texture::sample); `albedo` itself when there is no texture.
  glm::vec3 albedoAt(glm::vec2 uv, float footprint) const;
  // albedo times its texture's mean texel (the texture's own mean, not weighted by the area the
  // texels cover on a mesh): a grey or constant stand-in where one albedo is needed.
  glm::vec3 meanAlbedo() const;
  // The emitted radiance at uv, its texture filtered as albedoAt filters colour.
  glm::vec3 emissionAt(glm::vec2 uv, float footprint) const;
  // Whether a masked material is cut out at uv (alpha filtered as albedoAt filters colour).
  bool cutAt(glm::vec2 uv, float footprint) const;
};

// The width in uv units of a footprint `worldWidth` across on triangle t of mesh m: the triangle's
// uv area over its world area, square-rooted (a ray cone's or a pixel's footprint, for
// Material::albedoAt). 0 when the mesh has no texture coordinates or the triangle no area.
float uvFootprint(const Mesh& m, std::size_t triangle, double worldWidth);
// The texture coordinates at barycentrics (u, v) of triangle t (weights 1-u-v, u, v on its three
// corners); (0, 0) when the mesh has none.
glm::vec2 texcoordAt(const Mesh& m, std::size_t triangle, double u, double v);

struct SphericalLightSource {
  glm::vec3 position{0.0f};
  float radius = 0.1f;
  glm::vec3 radiance{1.0f};
  bool shadeDirect = true; // false: reaches surfaces only through probe samples taken from it
  // false ("drawn": "per-pixel" in scene files): its direct light is left out of baked volumes,
  // for the renderer to draw per pixel; its bounces stay in them.
  bool inProbes = true;
};

struct Camera {
  glm::vec3 position{0, 0, 4}, target{0, 0, 0}, up{0, 1, 0};
  float fovYDegrees = 45.0f, nearPlane = 0.1f, farPlane = 100.0f;
  // Photographic exposure in stops: 8-bit outputs (PNG, the viewer's window) show linear radiance
  // times 2^exposure through the sRGB curve. Renderers and EXR outputs ignore it.
  float exposure = 0.0f;
  glm::mat4 clipFromWorld(float aspect) const;
};

struct ProbeSampleSource {
  glm::vec3 position{0.0f};
  ShRgb radiance;                   // radiance SH at position
  std::vector<glm::dvec3> gradient; // 3 per coefficient: d/dx, d/dy, d/dz (index 3*i + axis)
};

// One term of the distant environment as the scene file gave it, before projection to SH. The SH
// renderers use `Scene::environment`; the reference renderer samples these: the full-resolution
// map, the sun as a cone, and so on.
struct EnvironmentSource {
  enum class Kind { LatLongMap, CubeMap, Coefficients, Directional, Disc, Hemisphere };
  Kind kind = Kind::Coefficients;
  double intensity = 1.0;               // scales the whole term
  std::shared_ptr<const Image> latLong; // LatLongMap: radiance, first row +Y
  std::shared_ptr<const CubeMap> cube;  // CubeMap: radiance, GL face order
  ShRgb coefficients;                   // Coefficients: radiance SH, Condon-Shortley
  glm::dvec3 direction{0.0, 1.0, 0.0};  // Directional, Disc: towards the light; Hemisphere: up
  glm::dvec3 color{1.0};                // Directional: intensity E_perp; Disc: radiance
  double halfAngle = 0.0;               // Disc
  glm::dvec3 sky{0.0}, ground{0.0};     // Hemisphere: radiance above and below the horizon
  // The term's orientation in the world (scene files' "rotation"): light the term, as given above
  // in its own frame, sends from direction d arrives from rotation * d. `Scene::environment` is
  // already turned; samplers look the term up at transpose(rotation) * d.
  glm::dmat3 rotation{1.0};
};

// What uncovered pixels show: black (the renderers' output, which the image tests compare) or the
// distant environment seen along the camera ray (drawBackground).
enum class Background { Black, Environment };

struct Scene {
  int shOrder = 3; // 2..5: the GLSL and the CPU shading evaluate this many bands
  Camera camera;
  Background background = Background::Black;
  std::vector<Material> materials{Material{"default", glm::vec3(0.8f)}};
  std::vector<Mesh> meshes;
  std::vector<SphericalLightSource> sphericalLights;
  ShRgb environment; // radiance SH of the distant environment; order 0 = none
  // Deringing of `environment` before the SH renderers convolve it (makeShadingBlocks; scene
  // files' "environment_window"): Hanning, Lanczos or auto (the widest non-negative Hanning) with
  // a cutoff (0: the shading order). The bake and the reference see the unwindowed light.
  WindowKind environmentWindow = WindowKind::None;
  double environmentWindowCutoff = 0.0;
  // The same environment at order kEnvironmentDetailOrder, as the scene file's terms project
  // (scene files fill it; order 0: none). What ray-cast bakes see where rays escape: through a
  // skylight or a window a probe sees a small piece of the sky, which bands l < shOrder cannot
  // carry. Used only while its first bands are `environment` (bakeEnvironment), so code that
  // replaces or clears `environment` need not know about it.
  ShRgb environmentDetail;
  // What `environment` was projected from (scene files fill it). Empty: `environment` is the
  // light itself, as for scenes built in code.
  std::vector<EnvironmentSource> environmentSources;
  std::vector<ProbeSampleSource> probeSamples;
  std::optional<VolumeGrid> volume; // the probe grid `prtlight bake` fills
  // A baked volume (with gradients) looked up per pixel, gradient-aware: on the GPU through a 3D
  // texture (gpu/shaders/volume.glsl), in cpu_ref through its mirror (volume_texture.hpp).
  std::shared_ptr<const RadianceVolume> lightingVolume;
  // What a loader chose for the user or left out, one sentence each ("camera.up: ..."), for the
  // caller to show as warnings; the scene is usable as it is.
  std::vector<std::string> loadWarnings;
};

// Whether the point at barycentrics (u, v) of triangle t of mesh m is cut out by its material: what
// ray casters' intersection filters ask (a point lookup in the texture's finest level).
bool cutOut(const Scene& scene, const Mesh& m, std::size_t triangle, double u, double v);

// The SH, at `order`, of the environment's disc and directional terms (the sun and the like, as
// listed in environmentSources, with their intensity and rotation): the direct light a volume of
// content sky-indirect leaves out. Zero when the scene lists no such terms.
ShRgb environmentDirectTerms(const Scene& scene, int order);

// The scene as a renderer draws it through a baked volume: lit by `volume` (per pixel) plus
// exactly what the volume's bake left out, as its record says (BakeRecord::content,
// perPixelLights): the spherical lights drawn per pixel, and the sky's disc and directional terms
// for a sky-indirect volume, or the whole sky for an indirect-only one. Everything else the
// volume holds is cleared, so nothing is counted twice or lost. Probe samples are dropped.
Scene litThroughVolume(Scene scene, std::shared_ptr<const RadianceVolume> volume);

inline constexpr int kEnvironmentDetailOrder = 8;

// The environment a bake sees: environmentDetail when its bands l < environment.order are
// `environment` (to 1e-9 of its largest coefficient), else `environment` itself. Condon-Shortley.
ShRgb bakeEnvironment(const Scene& scene);

// A UV sphere with outward normals.
Mesh makeSphere(const glm::vec3& center, float radius, int segments, int material = 0);

// A probe sample at p from the scene's spherical lights (exact SH) and environment (constant),
// with the gradient by central differences of step h (the analytic form belongs to the volume
// issue). Order as the scene's.
ProbeSampleSource probeSampleFromLights(const Scene& scene, const glm::vec3& p, double h = 1e-3);

// A 64-bit FNV-1a hash of everything a bake sees: meshes (positions, normals, indices,
// materials), materials, spherical lights, the environment SH, the environment's sources (map
// pixels, coefficient files, analytic terms, intensities) and the SH order. Not the camera, probe
// samples or lighting volume.
std::uint64_t contentHash(const Scene& scene);

// Turns the whole environment by R (active: light from d then comes from R d): the SH
// (`environment`) and every source's orientation, so the SH renderers, the bake, the reference and
// the background all see the same turned sky.
void rotateEnvironment(Scene& scene, const glm::dmat3& R);

// Radiance of the distant environment seen along unit direction d: the sources at full resolution
// (maps bilinear, coefficient files as SH, a disc's radiance inside its cap, hemispheres), or
// `environment` when there are no sources. Directional lights are deltas and are not seen.
glm::dvec3 environmentRadiance(const Scene& scene, const glm::dvec3& d);

// Fills the pixels of `image` (first row on top, the camera's aspect width/height) whose
// `covered` entry is 0 with environmentRadiance along the camera ray through the pixel centre.
// Throws Error when the sizes disagree.
void drawBackground(const Scene& scene, Image& image, const std::vector<std::uint8_t>& covered);

// Throws Error naming what is wrong (empty mesh, index out of range, NaN position, ...).
void validateScene(const Scene& scene);
// validateScene without the meshes' vertices and indices (their materials are checked): for a
// frame whose geometry is already on the GPU (gl::Renderer::setLighting).
void validateLighting(const Scene& scene);

} // namespace prtlight
