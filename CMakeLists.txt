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
option(PRTLIGHT_BUILD_TOOLS "Build the prtlight CLI" ON)

# Warnings live in an INTERFACE target so that consumers of the installed package do not inherit them.
add_library(prtlight_warnings INTERFACE)
target_compile_options(prtlight_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                   -Wno-sign-conversion)

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)

add_subdirectory(runtime)
add_subdirectory(gl)
add_subdirectory(cpu_ref)
add_subdirectory(bake)
if(PRTLIGHT_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(PRTLIGHT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PRTLIGHT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/Install.cmake)
