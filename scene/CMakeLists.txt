# prtlight::scene: the fixed scene (meshes, materials, camera, lights, environment, probes).
prtlight_module(scene SOURCES src/scene.cpp PUBLIC prtlight_volume prtlight_lighting)
