# A GL application that links prtlight from its install prefix (docs/host-app.md):
#   cp -r PREFIX/share/prtlight/examples/host_app . && cmake -S host_app -B build -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build && ./build/host_app
cmake_minimum_required(VERSION 3.25)
project(prtlight_host_app CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(prtlight REQUIRED)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)

add_executable(host_app main.cpp)
target_link_libraries(host_app PRIVATE prtlight::gl prtlight::runtime glfw OpenGL::OpenGL)
