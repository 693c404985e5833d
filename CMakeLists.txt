cmake_minimum_required(VERSION 3.25)
project(prtlight VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PRTLIGHT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PRTLIGHT_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PRTLIGHT_BUILD_TOOLS "Build the prtlight CLI (needs PRTLIGHT_BUILD_BAKE and _GL)" ON)
option(PRTLIGHT_BUILD_GL "Build gl/ and the samples (OpenGL: EGL, OSMesa)" ON)
option(PRTLIGHT_BUILD_BAKE "Build bake/ (Embree)" ON)
option(PRTLIGHT_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

# Warnings live in an INTERFACE target so that consumers of the installed package do not inherit them.
add_library(prtlight_warnings INTERFACE)
target_compile_options(prtlight_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                   -Wno-sign-conversion)
# Private headers shared between modules (core/internal, sh/internal, gpu/internal, gl/internal),
# included by their path from the source root; never installed.
add_library(prtlight_internal INTERFACE)
target_include_directories(prtlight_internal INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)
include(cmake/Modules.cmake)
if(PRTLIGHT_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# The data's path, one folder a step (docs/architecture.md).
add_subdirectory(core)     # errors, images, parallel loops
add_subdirectory(sh)       # SH basis, coefficients, conventions, rotation
add_subdirectory(lighting) # analytic lights, env maps, irradiance, windowing, sun, Haar
add_subdirectory(volume)   # probe grids, lookup, gradients
add_subdirectory(scene)    # the fixed scene
add_subdirectory(gpu)      # the GPU contract: std140 blocks, their GLSL, scene -> blocks, CPU twin
add_subdirectory(io)       # files: images, JSON, scenes, volumes
add_subdirectory(cpu_ref)  # CPU rasteriser shading through the GPU contract
if(PRTLIGHT_BUILD_BAKE)
  add_subdirectory(bake)   # Embree bakes of volumes and transfer
  add_subdirectory(reference) # Monte Carlo of the light itself: what accuracy is measured against
endif()
if(PRTLIGHT_BUILD_GL)
  add_subdirectory(gl)     # contexts, programs, the renderer
endif()
add_subdirectory(testing)  # fixtures and image diffs for tests and reports (not installed)
# One target that reads as "the runtime": everything GL-free a GL application links.
add_library(prtlight_runtime INTERFACE)
add_library(prtlight::runtime ALIAS prtlight_runtime)
set_target_properties(prtlight_runtime PROPERTIES EXPORT_NAME runtime)
target_link_libraries(prtlight_runtime INTERFACE prtlight_core prtlight_sh prtlight_lighting
                                                 prtlight_volume prtlight_scene prtlight_gpu)
set_property(GLOBAL APPEND PROPERTY PRTLIGHT_INSTALL_TARGETS prtlight_runtime)

if(PRTLIGHT_BUILD_FUZZERS OR PRTLIGHT_BUILD_TESTS)
  add_subdirectory(fuzz)   # libFuzzer targets, and their committed inputs replayed by CTest
endif()
if(PRTLIGHT_BUILD_TOOLS AND PRTLIGHT_BUILD_BAKE AND PRTLIGHT_BUILD_GL)
  add_subdirectory(tools)
endif()
if(PRTLIGHT_BUILD_GL AND PRTLIGHT_BUILD_TOOLS AND PRTLIGHT_BUILD_BAKE)
  add_subdirectory(samples)
endif()
if(PRTLIGHT_BUILD_TESTS)
  add_subdirectory(tests)
  # Every test binary, for the sanitizer scripts (cmake --build ... --target prtlight_test_binaries).
  get_property(test_targets GLOBAL PROPERTY PRTLIGHT_TEST_TARGETS)
  add_custom_target(prtlight_test_binaries DEPENDS ${test_targets})
endif()
if(PRTLIGHT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/Install.cmake)
