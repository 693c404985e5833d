#pragma once
// The CPU reference renderer: the same image as gl::Renderer with the same runtime math and no GL.
// The rasteriser follows GL's rules (pixel centres, 8-bit sub-pixel snapping as llvmpipe does,
// a top-left style tie rule, back-face culling of clockwise triangles, near-plane clipping,
// perspective-correct attributes, linear window-space depth with GL_LESS), so images can be
// compared pixel by pixel. Shading calls gpu/shading.hpp, which the GLSL mirrors.
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <prtlight/core/image.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/scene/scene.hpp>

namespace prtlight::cpu_ref {

// Per-pixel surface data, first row on top; material < 0 marks background.
struct GBuffer {
  int width = 0, height = 0;
  std::vector<glm::vec3> position, normal; // world space, normal not yet normalised
  // Interpolated Mesh::vertexRadiance (0 without), times the albedo there where it is per unit
  // albedo (Mesh::vertexRadiancePerAlbedo).
  std::vector<glm::vec3> radiance;
  std::vector<int> material;
  std::vector<float> depth;
  // Interpolated Mesh::texcoords (0 without), and the distance in uv to the next pixel's
  // (Material::albedoAt's footprint, a GPU's mip selection).
  std::vector<glm::vec2> texcoord;
  std::vector<float> texcoordFootprint;
};

GBuffer rasterize(const Scene& scene, int width, int height);
// Exit radiance albedo/pi * E per covered pixel (0 elsewhere), as mesh_frag.glsl computes it.
Image shade(const Scene& scene, const ShadingBlocks& blocks, const GBuffer& gbuffer);
// rasterize + shade. Multithreaded (oneTBB), deterministic.
Image render(const Scene& scene, int width, int height);

} // namespace prtlight::cpu_ref
