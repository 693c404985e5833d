# Built by default, never run as tests: see docs/benchmarks.md for the commands.
add_executable(prtlight_bench bench_sh.cpp)
target_link_libraries(prtlight_bench PRIVATE prtlight::runtime benchmark::benchmark)
