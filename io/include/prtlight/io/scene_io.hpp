#pragma once
// The scene file: a small JSON format (docs/scene.md) naming meshes (OBJ through tinyobjloader,
// glTF through tinygltf, or generated spheres), materials, spherical lights, an environment
// (HDR map, coefficient file or analytic lights, summed), a camera and probe samples. Paths are
// relative to the scene file. Errors name the field: `scene.json: meshes[1].material: ...`.
#include <string>

#include <prtlight/scene/scene.hpp>

namespace prtlight::io {

Scene loadScene(const std::string& path);
Scene parseScene(const std::string& jsonText, const std::string& baseDir,
                 const std::string& label = "scene");

// Triangle mesh from an OBJ file; smooth area-weighted normals when the file has none; winding
// made counter-clockwise-outward when the signed volume says it is reversed (keepWinding: the
// file's winding as it is).
Mesh loadObj(const std::string& path, bool keepWinding = false);
// All triangle primitives of a glTF (.gltf or .glb) file, with node transforms applied.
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
