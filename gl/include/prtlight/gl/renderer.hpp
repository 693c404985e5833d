#pragma once
// Draws a fixed scene with diffuse shading from the SH irradiance of spherical lights, the
// environment, probe samples and a lighting volume: into the host's framebuffer (draw), or
// offscreen (an FBO with RGBA32F colour and 24-bit depth) and read back (renderFrame).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <prtlight/core/image.hpp>
#include <prtlight/gl/context.hpp>
#include <prtlight/gl/lighting.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/gpu/volume_texture.hpp>
#include <prtlight/scene/scene.hpp>

namespace prtlight::gl {

// Colour target of renderFrame: RGBA32F keeps linear radiance; RGBA8 stores the shader's output
// clamped to [0, 1] in 8 bits (read back as value / 255), as an LDR application would.
enum class TargetFormat { Rgba32F, Rgba8 };

class Renderer {
public:
  void setTargetFormat(TargetFormat format) { format_ = format; }
  explicit Renderer(Context& context);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads the scene's meshes once; later frames reuse them.
  void setScene(const Scene& scene);
  // Everything of setScene but the meshes, for a frame loop whose geometry stays: lights,
  // environment, probe samples, volume, camera and materials. `scene.meshes` must be the meshes
  // setScene uploaded, in count and materials (their vertices are not read again); throws Error
  // otherwise, or before setScene.
  void setLighting(const Scene& scene);
  // The same, taking the scene's lighting without copying its meshes (a frame loop's temporary).
  void setLighting(Scene&& scene);
  // Replaces mesh `mesh`'s precomputed exit radiance (Mesh::vertexRadiance), one value per
  // vertex, with one buffer write and no other upload: per-vertex transfer relit frame by frame.
  // Empty removes it. Throws Error before setScene, for a mesh out of range, a count other than
  // the mesh's vertex count, or a non-finite value; the renderer is then unchanged. `perAlbedo`:
  // as Mesh::vertexRadiancePerAlbedo.
  void setVertexRadiance(std::size_t mesh, const std::vector<glm::vec3>& radiance,
                         bool perAlbedo = false);
  // Draws the current scene: uniform blocks (lights, environment, probes) are rebuilt and uploaded
  // every frame, meshes are not. Linear RGB, first row on top.
  Image renderFrame(int width, int height);
  // setScene + renderFrame. Throws Error for invalid scenes or GL failures.
  Image render(const Scene& scene, int width, int height);

  // Where draw() draws: a framebuffer of the current context (0: the default one, a window's),
  // its size, and whether to clear colour (to 0) and depth first. The host owns it.
  // `srgbScale` > 0 writes display values for a window: radiance times srgbScale (2^exposure)
  // through the sRGB curve, clamped; 0 writes linear radiance.
  struct DrawTarget {
    unsigned framebuffer = 0;
    int width = 0, height = 0;
    bool clear = true;
    float srgbScale = 0.0f;
  };
  // Draws the current scene into `target` with no framebuffer of its own and no readback: the
  // host's frame loop path. The lighting (lighting()) uploads only blocks that changed since the
  // last frame. Sets the viewport, depth test and back-face culling it needs; leaves `target`
  // bound. Throws Error before setScene or for an empty size.
  void draw(const DrawTarget& target);
  // Explicit readback of a framebuffer's colour attachment 0 (tests, the CLI): linear RGB, first
  // row on top; coverage() follows it.
  Image readPixels(unsigned framebuffer, int width, int height);
  // The GPU lighting state draw() uses; a host can bind it to its own programs too.
  Lighting& lighting() { return *lighting_; }
  // Per pixel of the last image read back (renderFrame, or a capture's last face), first row on
  // top: 1 where a mesh was drawn, 0 where the clear colour shows (what drawBackground fills).
  const std::vector<std::uint8_t>& coverage() const { return coverage_; }

  // Shades per-pixel world positions and normals (first row on top, width*height each) with
  // per-pixel albedo (albedo < 0 in x marks background) through gbuffer_frag.glsl: the lighting
  // terms only (no emission, vertex radiance or lighting volume).
  Image shadeGBuffer(const Scene& scene, int width, int height,
                     const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                     const std::vector<glm::vec3>& albedo);

  // The seed's "render scene from p, 6 times": the current scene's incident radiance at p as six
  // faceSize^2 faces (RGBA32F, texel directions as cubeTexelDirection), surfaces shaded as in
  // renderFrame (direct light, unshadowed), the environment behind them from its radiance SH (at
  // most order 5). Spherical lights are what the scene's meshes make of them: captureScene adds
  // them as emissive spheres.
  CubeMap captureCube(const glm::vec3& p, int faceSize);
  // The same capture projected to SH (orders 1..5) on the GPU by a compute shader
  // (capture_project_comp.glsl): texel radiance x exact solid angle x basis, reduced per work
  // group; only the groups' sums are read back.
  ShRgb captureProjected(const glm::vec3& p, int faceSize, int order);
  // The current scene (meshes are on the GPU and not kept here).
  const Scene& currentScene() const { return scene_; }

private:
  friend class RendererInternals; // gl/internal: the layout tests' and benchmarks' access
  void uploadBlocks(const ShadingBlocks& blocks, bool force = true);
  std::vector<int> uniformOffsets(int shOrder, const std::vector<std::string>& names);
  unsigned program(int shOrder, bool gbuffer = false, bool volume = false,
                   bool probeSamples = true);
  unsigned skyProgram(int order);
  void bindVolume(unsigned prog);
  void setOutputTransform(unsigned prog, float srgbScale);
  void drawMeshes(unsigned prog);
  unsigned projectProgram(int order);
  void renderCaptureFaces(const glm::vec3& p, int faceSize,
                          const std::function<void(int face, unsigned colorTexture)>& perFace);
  static constexpr unsigned kBoundFramebuffer = ~0u; // readBack: whatever is bound
  Image readBack(unsigned framebuffer, int width, int height);
  void releaseMeshes();
  Context& context_;
  // key: order * 8 + probeSamples * 4 + volume * 2 + gbuffer; sky: -order
  std::map<int, unsigned> programs_;
  std::unique_ptr<Lighting> lighting_;
  struct GpuMesh {
    unsigned vao = 0, buffers[5] = {}; // positions, normals, indices, radiance, texcoords
    int indexCount = 0, material = 0;
    std::size_t vertexCount = 0;
    bool hasRadiance = false;
    bool radiancePerAlbedo = false; // Mesh::vertexRadiancePerAlbedo
  };
  // A material's texture (albedo or emission) on the GPU (RGBA16F, linear, mip-mapped by
  // glGenerateTextureMipmap), uploaded at its first draw; kept with the texture so the key stays
  // alive.
  unsigned gpuTexture(const std::shared_ptr<const Texture>& texture);
  std::map<const Texture*, std::pair<std::shared_ptr<const Texture>, unsigned>> textures_;
  static constexpr int kAlbedoTextureUnit = 4, kEmissionTextureUnit = 5;
  // Mesh::vertexRadiance into the mesh's radiance buffer (attribute 2), or off when empty.
  static void uploadVertexRadiance(GpuMesh& mesh, const std::vector<glm::vec3>& radiance);
  std::vector<GpuMesh> meshes_;
  Scene scene_;
  ShadingBlocks blocks_; // made from scene_ by setScene/setLighting, used by every draw
  bool hasScene_ = false;
  TargetFormat format_ = TargetFormat::Rgba32F;
  std::vector<std::uint8_t> coverage_;
};

// Incident radiance SH at p by GL capture: setScene(captureScene(scene)), the six faces projected
// with the exact texel solid angles (on the GPU for orders 1..5, captureProjected). Spherical
// lights are drawn into the faces as emissive spheres, so they hide what lies behind them and
// surfaces hide them (partial visibility to within the texels); each light's rasterisation error
// (its exact cap minus what the texel centres make of it unoccluded) is added back, so a fully
// visible light is exact at any face size. Surfaces are lit directly and unshadowed (GL has no
// shadow rays): at 0 bounces (black or emissive surfaces) this is bake::incidentRadiance with
// texel-centre rays, which a test compares it with; bounce light with visibility is the Embree
// bake's. Also the way to sample lighting on the fly at an object's centre.
ShRgb captureRadiance(Renderer& renderer, const Scene& scene, const glm::vec3& p, int order,
                      int faceSize = 32);
// The scene a capture draws (probe samples and lighting volume removed, every spherical light
// shading surfaces and drawn as an emissive sphere), and the capture at p with that scene already
// set: many probes, one upload.
Scene captureScene(const Scene& scene);
ShRgb captureRadianceAt(Renderer& renderer, const glm::vec3& p, int order, int faceSize = 32);

} // namespace prtlight::gl
