# prtlight::sh: the real SH basis of any order, coefficient sets and conventions, rotation.
prtlight_module(sh SOURCES src/sh.cpp src/coeffs.cpp src/rotation.cpp src/rotation_avx512.cpp PUBLIC prtlight_core glm::glm)
prtlight_module_tests(sh SOURCES tests/sh_test.cpp tests/rotation_test.cpp
                      LIBS prtlight::sh prtlight::lighting prtlight::testing)
