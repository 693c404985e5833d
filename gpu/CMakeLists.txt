# prtlight::gpu: the GPU contract, GL-free. The std140 block structs (blocks.hpp) and their GLSL
# (shaders/), the packing of a scene into blocks (shading_blocks), the volume texture layout, and
# the CPU twin of the shaders (shading). Constants shared with GLSL are printed from the C++ by
# generator/ at build time, then every GLSL file is embedded as a string.
add_executable(prtlight_generate_glsl generator/generate_glsl.cpp)
target_link_libraries(prtlight_generate_glsl PRIVATE prtlight_lighting prtlight_internal prtlight_warnings)
target_include_directories(prtlight_generate_glsl PRIVATE include)

set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/shaders)
set(generated_glsl ${generated_dir}/sh_basis.glsl ${generated_dir}/generated_constants.glsl)
add_custom_command(
  OUTPUT ${generated_glsl}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${generated_dir}
  COMMAND prtlight_generate_glsl ${generated_dir}
  DEPENDS prtlight_generate_glsl
  COMMENT "Printing the GLSL constants from the C++ headers")

file(GLOB shader_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded} -DSHADER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/shaders
          -DGENERATED_DIR=${generated_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${shader_files} ${generated_glsl} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders")

prtlight_module(gpu
  SOURCES src/shading.cpp src/shading_blocks.cpp src/volume_texture.cpp ${embedded}
  PUBLIC prtlight_scene)
set(PRTLIGHT_GENERATED_GLSL ${generated_glsl} PARENT_SCOPE)

prtlight_module_tests(gpu
  SOURCES tests/blocks_test.cpp tests/shading_test.cpp tests/volume_texture_test.cpp tests/glsl_constants_test.cpp
  LIBS prtlight::gpu prtlight::io prtlight::testing
  DEFINITIONS PRTLIGHT_SHADER_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/shaders")
