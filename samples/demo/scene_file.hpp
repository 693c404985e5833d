#pragma once
// The main job on a scene as authored (issue 31): `prtlight_demo OUT --scene FILE` loads a scene
// file (its glTF or OBJ meshes with their materials, textures, lights and camera), bakes its
// volume with the sky and the bounces in it (its spherical lights drawn per pixel), draws it
// through the volume on the GL renderer, and measures the picture against the reference renderer.
#include <filesystem>
#include <string>

namespace prtlight::demo {

// Writes OUT/scene.{png,exr}, OUT/scene_reference.{png,exr}, OUT/scene.vol and OUT/scene.json
// and prints the figures; returns the exit status. The scene file must have a "volume" section.
int runSceneFile(const std::filesystem::path& out, const std::string& scenePath);

} // namespace prtlight::demo
