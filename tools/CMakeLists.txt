# The CLI: cli_main.cpp holds the table of subcommands, commands/ one file per subcommand. They are
# loadable libraries (libprtlight_cli.so, and libprtlight_cli_light.so for the commands that need
# no images, GL or Embree) that the small `prtlight` launcher opens after it has installed its
# error handling (launcher.cpp and command_table.hpp say why).
set(cli_light_commands commands/light.cpp commands/rotate.cpp commands/eval.cpp commands/export.cpp
                       commands/merge.cpp commands/probe.cpp commands/info.cpp commands/relight.cpp)
# The light commands are compiled once and linked into both libraries; only cli_main.cpp differs
# between the two (its command table), so it alone is compiled twice.
add_library(prtlight_cli_light_commands OBJECT cli_util.cpp ${cli_light_commands})
target_link_libraries(prtlight_cli_light_commands PRIVATE prtlight::runtime prtlight::io
                                                          CLI11::CLI11 nlohmann_json::nlohmann_json prtlight_warnings)
add_library(prtlight_cli_impl MODULE cli_main.cpp cli_images.cpp
  commands/project.cpp commands/irradiance_map.cpp commands/haar.cpp commands/bake.cpp
  commands/render.cpp)
set_target_properties(prtlight_cli_impl PROPERTIES OUTPUT_NAME prtlight_cli)
target_link_libraries(prtlight_cli_impl PRIVATE prtlight_cli_light_commands prtlight::runtime prtlight::io prtlight::cpu_ref
                                                prtlight::bake prtlight::reference prtlight::gl
                                                CLI11::CLI11 nlohmann_json::nlohmann_json prtlight_warnings)
# The light library: the same table, without the commands that need images, GL or Embree. Linked
# --as-needed, so the codecs prtlight::io could bring are not loaded (test cli_light_library_is_light).
add_library(prtlight_cli_light MODULE cli_main.cpp)
target_compile_definitions(prtlight_cli_light PRIVATE PRTLIGHT_CLI_LIGHT)
target_link_options(prtlight_cli_light PRIVATE -Wl,--as-needed)
target_link_libraries(prtlight_cli_light PRIVATE prtlight_cli_light_commands prtlight::runtime prtlight::io
                                                 CLI11::CLI11 nlohmann_json::nlohmann_json prtlight_warnings)
target_include_directories(prtlight_cli_light_commands PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(cli_library prtlight_cli_impl prtlight_cli_light)
  target_include_directories(${cli_library} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${cli_library} PRIVATE PRTLIGHT_VERSION="${PROJECT_VERSION}")
  set_target_properties(${cli_library} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

file(RELATIVE_PATH cli_library_from_bin "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}/prtlight")
add_executable(prtlight_cli launcher.cpp)
set_target_properties(prtlight_cli PROPERTIES OUTPUT_NAME prtlight)
target_compile_definitions(prtlight_cli PRIVATE PRTLIGHT_CLI_LIBRARY_FROM_BIN="${cli_library_from_bin}")
target_include_directories(prtlight_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(prtlight_cli PRIVATE ${CMAKE_DL_LIBS} prtlight_warnings)
add_dependencies(prtlight_cli prtlight_cli_impl prtlight_cli_light)

# The CLI as users run it: exit codes, messages, files written.
prtlight_module_tests(cli SOURCES tests/cli_test.cpp tests/cli_reliability_test.cpp tests/cli_assets_test.cpp
                              tests/cli_volume_content_test.cpp tests/cli_textures_test.cpp
                      LIBS prtlight::io prtlight::testing nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO
                      DEFINITIONS PRTLIGHT_CLI="$<TARGET_FILE:prtlight_cli>"
                                  PRTLIGHT_FUZZ_REGRESSIONS="${PROJECT_SOURCE_DIR}/fuzz/regressions"
                                  PRTLIGHT_TEST_ASSETS="${PROJECT_SOURCE_DIR}/tests/assets")
if(TARGET prtlight_cli_tests)
  add_dependencies(prtlight_cli_tests prtlight_cli)
  # The light library must not bring the image codecs, GL or Embree back (start-up cost).
  add_test(NAME cli_light_library_is_light
           COMMAND bash -c "! ldd \"$<TARGET_FILE:prtlight_cli_light>\" | grep -E 'OpenImageIO|libGL|libEGL|OSMesa|embree|LLVM'")
endif()
