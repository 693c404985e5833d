# prtlight::io: files. Images and env maps (OpenImageIO), coefficient JSON (nlohmann-json), scene
# files with OBJ / glTF meshes (tinyobjloader, tinygltf), volume files (checksummed, mappable).
prtlight_module(io
  SOURCES src/image_io.cpp src/coeffs_json.cpp src/scene_io.cpp src/texture_io.cpp src/volume_file.cpp src/safe_write.cpp src/threejs_grid.cpp
  PUBLIC prtlight_scene
  PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF)
prtlight_module_tests(io
  SOURCES tests/interop_io_test.cpp tests/volume_file_test.cpp tests/scene_io_test.cpp tests/threejs_grid_test.cpp
  LIBS prtlight::io prtlight::testing nlohmann_json::nlohmann_json
  DEFINITIONS PRTLIGHT_TEST_SCENES="${PROJECT_SOURCE_DIR}/tests/scenes")
