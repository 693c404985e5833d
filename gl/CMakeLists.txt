# prtlight::gl: contexts (EGL, OSMesa, host), embedded GLSL, uniform blocks, renderer.
find_program(PRTLIGHT_GLAD glad PATHS /usr/bin REQUIRED)
find_library(PRTLIGHT_OSMESA_LIB OSMesa REQUIRED)
find_library(PRTLIGHT_EGL_LIB EGL REQUIRED)

# GL 4.5 core loader, generated offline from the specs python3-glad ships (--reproducible).
set(glad_dir ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${glad_dir}/src/gl.c ${glad_dir}/include/glad/gl.h
  COMMAND ${PRTLIGHT_GLAD} --api gl:core=4.5 --extensions= --out-path ${glad_dir} --quiet --reproducible c
  COMMENT "Generating the GL 4.5 core loader with glad"
  VERBATIM)
add_library(prtlight_glad STATIC ${glad_dir}/src/gl.c)
target_include_directories(prtlight_glad PUBLIC $<BUILD_INTERFACE:${glad_dir}/include>)
set_target_properties(prtlight_glad PROPERTIES LINKER_LANGUAGE C)

# Shaders are real files in shaders/, embedded as strings at build time.
file(GLOB shader_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded} -DSHADER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/shaders
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${shader_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders")

add_library(prtlight_gl
  src/context.cpp
  src/program.cpp
  src/renderer.cpp
  ${embedded})
add_library(prtlight::gl ALIAS prtlight_gl)
set_target_properties(prtlight_gl PROPERTIES EXPORT_NAME gl)
target_include_directories(prtlight_gl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(prtlight_gl PUBLIC prtlight_runtime
  PRIVATE prtlight_glad ${PRTLIGHT_OSMESA_LIB} ${PRTLIGHT_EGL_LIB} $<BUILD_INTERFACE:prtlight_warnings>)
