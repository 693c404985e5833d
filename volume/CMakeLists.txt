# prtlight::volume: radiance volumes (probe grids, Greger98 / Mantiuk02) with SH gradients
# (Annen04), lookup and validity.
prtlight_module(volume SOURCES src/volume.cpp src/transfer_volume.cpp PUBLIC prtlight_sh
                PRIVATE TBB::tbb)
prtlight_module_tests(volume SOURCES tests/volume_test.cpp tests/transfer_volume_test.cpp LIBS prtlight::volume prtlight::lighting prtlight::testing)
target_compile_options(prtlight_volume PRIVATE -ffp-contract=fast -fno-math-errno) # as in sh/CMakeLists.txt
