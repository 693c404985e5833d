#pragma once
// The scene file: a small JSON format (docs/scene.md) naming meshes (OBJ through tinyobjloader,
// glTF through tinygltf, or generated spheres), materials, spherical lights, an environment
// (HDR map, coefficient file or analytic lights, summed), a camera and probe samples. Paths are
// relative to the scene file. Errors name the field: `scene.json: meshes[1].material: ...`.
#include <optional>
#include <string>
#include <vector>

#include <prtlight/scene/scene.hpp>

namespace prtlight::io {

Scene loadScene(const std::string& path);
Scene parseScene(const std::string& jsonText, const std::string& baseDir,
                 const std::string& label = "scene");

// What a mesh file says beyond its triangles, as the file says it (docs/scene.md, "What is read
// from glTF and OBJ"); the scene parser turns it into materials, lights and a camera.
struct MeshFile {
  Mesh mesh;                         // every triangle, merged (what loadObj / loadGltf return)
  std::vector<int> triangleMaterial; // per triangle: an index into materials, or -1 for none
  // glTF: diffuse albedo = baseColorFactor x (1 - metallicFactor), emission = emissiveFactor x
  // KHR_materials_emissive_strength; OBJ (.mtl): Kd and Ke.
  std::vector<Material> materials;
  struct PointLight {
    std::string name;
    glm::vec3 position{0.0f}, color{1.0f};
    double intensity = 1.0; // glTF: candela (KHR_lights_punctual)
    double radius = 0.0;    // extras.radius when the file gives one; 0: not given
  };
  std::vector<PointLight> pointLights;
  struct DirectionalLight {
    std::string name;
    glm::dvec3 towardLight{0, 1, 0};
    glm::vec3 color{1.0f};
    double intensity = 1.0; // glTF: lux
  };
  std::vector<DirectionalLight> directionalLights;
  std::optional<Camera> camera; // the first perspective camera met in the node tree
  // What the file uses that prtlight does not read, one sentence each (textures, alpha modes,
  // extensions, light ranges): shown as warnings.
  std::vector<std::string> ignored;
};

// Triangle mesh from an OBJ file; smooth area-weighted normals when the file has none; winding
// made counter-clockwise-outward when the signed volume says it is reversed (keepWinding: the
// file's winding as it is). The .mtl materials its faces use come with it.
MeshFile readObjFile(const std::string& path, bool keepWinding = false);
Mesh loadObj(const std::string& path, bool keepWinding = false);
// All triangle primitives of a glTF (.gltf or .glb) file, with node transforms applied, with
// their materials, KHR_lights_punctual lights and the first camera. A spot light, or an extension
// the file requires and prtlight does not read, is an Error.
MeshFile readGltfFile(const std::string& path);
Mesh loadGltf(const std::string& path);

// How a scene file's mesh faces are oriented ("faces": "auto" | "keep" | "flip", docs/scene.md).
// Auto: a closed mesh (every edge shared by exactly two triangles) that encloses the probe grid's
// centre, a spherical light or the camera is a room and faces inwards; other closed meshes face
// outwards; open meshes keep the loader's winding (OBJ: outward by signed volume; glTF: the
// file's). Keep: the file's winding. Flip: the file's winding reversed.
enum class FaceOrientation { Auto, Keep, Flip };
bool isClosedMesh(const Mesh& mesh);
// Ray-crossing parity: whether p lies inside a closed mesh.
bool meshEncloses(const Mesh& mesh, const glm::dvec3& p);

} // namespace prtlight::io
