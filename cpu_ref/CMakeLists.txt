# prtlight::cpu_ref: the CPU reference renderer (runtime only, no GL). Never fast-math, and no FMA
# contraction, so the arithmetic is what the source says.
add_library(prtlight_cpu_ref src/renderer.cpp)
add_library(prtlight::cpu_ref ALIAS prtlight_cpu_ref)
set_target_properties(prtlight_cpu_ref PROPERTIES EXPORT_NAME cpu_ref)
target_include_directories(prtlight_cpu_ref PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(prtlight_cpu_ref PRIVATE -fno-fast-math -ffp-contract=off)
target_link_libraries(prtlight_cpu_ref PUBLIC prtlight_runtime PRIVATE TBB::tbb $<BUILD_INTERFACE:prtlight_warnings>)
