# prtlight::gl: the OpenGL side. Contexts (EGL, OSMesa, host), programs from the GPU contract's
# embedded GLSL, the renderer, GPU cube capture.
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
set_property(GLOBAL APPEND PROPERTY PRTLIGHT_INSTALL_TARGETS prtlight_glad)

prtlight_module(gl
  SOURCES src/context.cpp src/program.cpp src/renderer.cpp src/lighting.cpp
  PUBLIC prtlight_gpu
  PRIVATE prtlight_glad ${PRTLIGHT_OSMESA_LIB} ${PRTLIGHT_EGL_LIB})

# Rendering tests: OSMesa against cpu_ref and the goldens, std140 offsets from the linked program,
# contexts, GPU capture against the Embree bake.
prtlight_module_tests(gl
  SOURCES tests/render_test.cpp tests/levels_test.cpp tests/host_path_test.cpp
  LIBS prtlight::gl prtlight_glad prtlight::cpu_ref prtlight::bake prtlight::reference prtlight::io prtlight::testing ${PRTLIGHT_OSMESA_LIB} TBB::tbb
  DEFINITIONS PRTLIGHT_TEST_SCENES="${PROJECT_SOURCE_DIR}/tests/scenes"
              PRTLIGHT_TEST_GOLDENS="${PROJECT_SOURCE_DIR}/tests/goldens"
              PRTLIGHT_TEST_OUTPUT="${CMAKE_BINARY_DIR}/test-output")
