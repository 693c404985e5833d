# prtlight::sh: the real SH basis of any order, coefficient sets and conventions, rotation.
prtlight_module(sh SOURCES src/sh.cpp src/coeffs.cpp src/rotation.cpp src/rotation_avx512.cpp PUBLIC prtlight_core glm::glm)
prtlight_module_tests(sh SOURCES tests/sh_test.cpp tests/rotation_test.cpp
                      LIBS prtlight::sh prtlight::lighting prtlight::testing)
# Fused multiply-adds in the kernels: -std=c++20 (no GNU extensions) otherwise turns contraction
# off, and the FMA clones would run separate multiplies and adds. -fno-math-errno: nothing here
# reads errno, and with it std::sqrt kept a call to sqrtf for negative arguments whose spills gave
# the kernels around it a 64-byte-aligned frame (a -march=native build's spherical light o3 was
# 1.05x slower than the default build for it).
target_compile_options(prtlight_sh PRIVATE -ffp-contract=fast -fno-math-errno)
