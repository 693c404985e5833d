# The demo (the README's main job) and the sample viewer.

# The sample viewer: GLFW window + Dear ImGui (Debian's libimgui-dev ships the GLFW and OpenGL 3
# backends in libimgui.a).
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
add_executable(prtlight_viewer viewer/viewer.cpp)
target_link_libraries(prtlight_viewer PRIVATE prtlight::runtime prtlight::io prtlight::gl prtlight::bake
                                              prtlight_glad glfw PkgConfig::IMGUI TBB::tbb ${CMAKE_DL_LIBS})
target_include_directories(prtlight_viewer PRIVATE /usr/include/imgui)
target_compile_definitions(prtlight_viewer PRIVATE
  PRTLIGHT_VIEWER_DEFAULT_SCENE="${CMAKE_CURRENT_SOURCE_DIR}/viewer/scene.json")

# The main job; Dear ImGui's font atlas draws the captions of its figure (no window involved).
add_executable(prtlight_demo demo/demo.cpp demo/demo_parts.cpp demo/time_of_day.cpp demo/scene_file.cpp)
target_link_libraries(prtlight_demo PRIVATE prtlight::runtime prtlight::io prtlight::gl prtlight::cpu_ref
                                            prtlight::bake prtlight::reference prtlight_internal TBB::tbb nlohmann_json::nlohmann_json
                                            PkgConfig::IMGUI prtlight_warnings)
target_include_directories(prtlight_demo PRIVATE /usr/include/imgui)
