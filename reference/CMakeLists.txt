# prtlight::reference: the reference renderer (Monte Carlo of the light itself, Embree rays). It
# uses cpu_ref's rasteriser for primary hits only, never the GPU contract's shading or blocks.
prtlight_module(reference SOURCES src/renderer.cpp PUBLIC prtlight_scene
                PRIVATE prtlight_cpu_ref embree TBB::tbb)
prtlight_module_tests(reference SOURCES tests/reference_test.cpp
                      LIBS prtlight::reference prtlight::io prtlight::testing)
