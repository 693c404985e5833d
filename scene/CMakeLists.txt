# prtlight::scene: the fixed scene (meshes, materials, camera, lights, environment, probes).
prtlight_module(scene SOURCES src/scene.cpp src/environment.cpp PUBLIC prtlight_volume prtlight_lighting)
prtlight_module_tests(scene SOURCES tests/environment_test.cpp LIBS prtlight::scene prtlight::testing)
