# docs/host-app.md's code fragments (extracted by run_consumer_test.cmake into fragment*.cpp),
# compiled against the installed package as a user's application would be.
cmake_minimum_required(VERSION 3.20)
project(tutorial_fragments CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(prtlight REQUIRED)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
file(GLOB fragments ${CMAKE_CURRENT_SOURCE_DIR}/fragment*.cpp)
add_library(tutorial_fragments OBJECT ${fragments})
target_include_directories(tutorial_fragments PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tutorial_fragments PRIVATE prtlight::gl prtlight::runtime glfw OpenGL::OpenGL)
