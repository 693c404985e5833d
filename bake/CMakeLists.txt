# prtlight::bake: CPU bakes of radiance volumes and transfer vectors by ray casting (Embree).
prtlight_module(bake SOURCES src/bake.cpp src/transfer.cpp PUBLIC prtlight_gpu PRIVATE embree TBB::tbb)
prtlight_module_tests(bake SOURCES tests/bake_test.cpp tests/transfer_test.cpp
                      tests/transport_test.cpp
                      LIBS prtlight::bake prtlight::cpu_ref prtlight::io prtlight::reference prtlight::testing)
