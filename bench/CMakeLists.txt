# Built by default, never run as tests: see docs/benchmarks.md for the commands.
add_executable(prtlight_bench bench_sh.cpp)
target_link_libraries(prtlight_bench PRIVATE prtlight::runtime benchmark::benchmark)

if(TARGET prtlight_gl AND TARGET prtlight_bake)
  add_executable(prtlight_bench_render bench_render.cpp)
  target_link_libraries(prtlight_bench_render PRIVATE prtlight::runtime prtlight::io prtlight::gl prtlight::cpu_ref
                                                      prtlight::bake prtlight_internal prtlight_glad benchmark::benchmark TBB::tbb)
  target_compile_definitions(prtlight_bench_render PRIVATE PRTLIGHT_BENCH_SCENES="${PROJECT_SOURCE_DIR}/tests/scenes")
  add_executable(prtlight_relight_images relight_images.cpp)
  target_link_libraries(prtlight_relight_images PRIVATE prtlight::runtime prtlight::io prtlight::gl prtlight::bake prtlight::testing)
  target_compile_definitions(prtlight_relight_images PRIVATE PRTLIGHT_BENCH_SCENES="${PROJECT_SOURCE_DIR}/tests/scenes")
endif()

# Not a benchmark: the program behind the tables of docs/haar.md (run by hand, prints CSV).
add_executable(prtlight_haar_report haar_report.cpp)
target_link_libraries(prtlight_haar_report PRIVATE prtlight::runtime prtlight::io prtlight::testing)

# Not a benchmark: the sun-extraction table of docs/envmaps.md (run by hand, prints CSV).
add_executable(prtlight_sun_report sun_report.cpp)
target_link_libraries(prtlight_sun_report PRIVATE prtlight::runtime prtlight::io)

# Not a benchmark: the mapped 256^3 volume figure of docs/reliability.md (run by hand).
add_executable(prtlight_volume_mmap_report volume_mmap_report.cpp)
target_link_libraries(prtlight_volume_mmap_report PRIVATE prtlight::runtime prtlight::io prtlight::testing)

if(TARGET prtlight_bake)
  # Not a benchmark: the shadowed-relighting tables of docs/haar.md (run by hand, prints CSV).
  add_executable(prtlight_relight_report relight_report.cpp)
  target_link_libraries(prtlight_relight_report PRIVATE prtlight::runtime prtlight::io prtlight::bake prtlight::testing)
  # Not a benchmark: the lookup error vs probe spacing of docs/volume.md (run by hand, prints CSV).
  add_executable(prtlight_volume_report volume_report.cpp)
  target_link_libraries(prtlight_volume_report PRIVATE prtlight::runtime prtlight::bake prtlight::testing)
  # Not a benchmark: the end-to-end room figure of docs/volume.md (baked vs ideal probe grid).
  add_executable(prtlight_room_volume_report room_volume_report.cpp)
  target_link_libraries(prtlight_room_volume_report PRIVATE prtlight::runtime prtlight::bake
                                                            prtlight::cpu_ref prtlight::reference
                                                            prtlight::io prtlight::testing
                                                            prtlight_internal)
  # Not a benchmark: the time-of-day table and strip of docs/relighting.md (relit vs re-bake vs
  # the reference renderer, 24 steps).
  add_executable(prtlight_time_of_day_report time_of_day_report.cpp)
  target_link_libraries(prtlight_time_of_day_report PRIVATE prtlight::runtime prtlight::bake
                                                            prtlight::cpu_ref prtlight::reference
                                                            prtlight::io prtlight::testing)
  # Not a benchmark: the self-shadowed seed figure of docs/relighting.md (probe samples of the
  # relit volume through the bunny's interreflected transfer, against the reference).
  add_executable(prtlight_self_shadow_report self_shadow_report.cpp)
  target_link_libraries(prtlight_self_shadow_report PRIVATE prtlight::runtime prtlight::bake
                                                            prtlight::cpu_ref prtlight::reference
                                                            prtlight::io prtlight::testing prtlight_internal)
  target_compile_definitions(prtlight_self_shadow_report PRIVATE PRTLIGHT_BENCH_SCENES="${PROJECT_SOURCE_DIR}/tests/scenes")
  # Not a benchmark: the gradient-safety table of docs/volume.md against the reference renderer.
  add_executable(prtlight_volume_lookup_report volume_lookup_report.cpp)
  target_link_libraries(prtlight_volume_lookup_report PRIVATE prtlight::runtime prtlight::bake
                                                              prtlight::reference prtlight::testing)
endif()
