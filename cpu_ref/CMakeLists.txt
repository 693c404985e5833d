# prtlight::cpu_ref: the CPU rasteriser that shades through the GPU contract's CPU twin (no GL).
# Never fast-math, and no FMA contraction, so the arithmetic is what the source says.
prtlight_module(cpu_ref SOURCES src/renderer.cpp PUBLIC prtlight_gpu PRIVATE TBB::tbb)
target_compile_options(prtlight_cpu_ref PRIVATE -fno-fast-math -ffp-contract=off)
