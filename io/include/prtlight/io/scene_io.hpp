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
// made counter-clockwise-outward when the signed volume says it is reversed.
Mesh loadObj(const std::string& path);
// All triangle primitives of a glTF (.gltf or .glb) file, with node transforms applied.
Mesh loadGltf(const std::string& path);

} // namespace prtlight::io
