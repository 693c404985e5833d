# libFuzzer targets for every parser (scripts/fuzz.sh builds them with clang).
foreach(name coeffs_json scene_json volume_file obj gltf envmap)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE prtlight::runtime prtlight::io)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
