# prtlight::core: the error type and the float image every later step passes along. Its internal/
# headers (parallel loops, SIMD dispatch) are private to the library's modules.
prtlight_module(core SOURCES src/image.cpp src/cpu_features.cpp)
