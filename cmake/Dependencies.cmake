# Every dependency comes from Debian packages (scripts/install-deps.sh); nothing downloads at build time.
find_package(glm REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(OpenImageIO REQUIRED CONFIG)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(tinyobjloader REQUIRED CONFIG)
find_package(TinyGLTF REQUIRED CONFIG)

include(${CMAKE_CURRENT_LIST_DIR}/prtlightFixOpenImageIO.cmake)

if(PRTLIGHT_BUILD_TOOLS)
  find_package(CLI11 REQUIRED CONFIG)
endif()
if(PRTLIGHT_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(PRTLIGHT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
