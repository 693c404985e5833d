# prtlight::lighting: light sources to SH: analytic lights, environment maps (lat-long and cube,
# exact texel solid angles), irradiance and windowing, the sun, Haar wavelets.
prtlight_module(lighting
  SOURCES src/lights.cpp src/envmap.cpp src/irradiance.cpp src/haar.cpp src/sun.cpp
  PUBLIC prtlight_sh
  PRIVATE TBB::tbb)
prtlight_module_tests(lighting
  SOURCES tests/lights_test.cpp tests/envmap_test.cpp tests/irradiance_test.cpp tests/haar_test.cpp
  LIBS prtlight::lighting prtlight::io prtlight::testing)
target_compile_options(prtlight_lighting PRIVATE -ffp-contract=fast -fno-math-errno) # as in sh/CMakeLists.txt
