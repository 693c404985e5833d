# prtlight::bake: CPU bakes of radiance volumes and transfer vectors by ray casting (Embree). It
# shares no code with the GPU contract: bounce light is ray cast, not shaded through the blocks.
prtlight_module(bake SOURCES src/bake.cpp src/transfer.cpp src/moving_lights.cpp PUBLIC prtlight_scene prtlight_lighting
                PRIVATE embree TBB::tbb)
prtlight_module_tests(bake SOURCES tests/bake_test.cpp tests/transfer_test.cpp
                      tests/transport_test.cpp tests/transfer_volume_test.cpp
                      LIBS prtlight::bake prtlight::cpu_ref prtlight::io prtlight::reference prtlight::testing)
