# The CLI: cli_main.cpp holds the table of subcommands, commands/ one file per subcommand. They are
# a loadable library (libprtlight_cli.so) that the small `prtlight` launcher opens after it has
# installed its error handling (launcher.cpp says why).
add_library(prtlight_cli_impl MODULE cli_main.cpp cli_util.cpp
  commands/light.cpp commands/project.cpp commands/rotate.cpp commands/eval.cpp
  commands/irradiance_map.cpp commands/export.cpp commands/haar.cpp commands/bake.cpp
  commands/merge.cpp commands/probe.cpp commands/info.cpp commands/render.cpp)
target_include_directories(prtlight_cli_impl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(prtlight_cli_impl PRIVATE PRTLIGHT_VERSION="${PROJECT_VERSION}")
set_target_properties(prtlight_cli_impl PROPERTIES OUTPUT_NAME prtlight_cli
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(prtlight_cli_impl PRIVATE prtlight::runtime prtlight::io prtlight::cpu_ref prtlight::bake prtlight::reference prtlight::gl
                                                CLI11::CLI11 nlohmann_json::nlohmann_json prtlight_warnings)

file(RELATIVE_PATH cli_library_from_bin "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}/prtlight")
add_executable(prtlight_cli launcher.cpp)
set_target_properties(prtlight_cli PROPERTIES OUTPUT_NAME prtlight)
target_compile_definitions(prtlight_cli PRIVATE PRTLIGHT_CLI_LIBRARY_FROM_BIN="${cli_library_from_bin}")
target_link_libraries(prtlight_cli PRIVATE ${CMAKE_DL_LIBS} prtlight_warnings)
add_dependencies(prtlight_cli prtlight_cli_impl)

# The CLI as users run it: exit codes, messages, files written.
prtlight_module_tests(cli SOURCES tests/cli_test.cpp tests/cli_reliability_test.cpp
                      LIBS prtlight::io prtlight::testing nlohmann_json::nlohmann_json
                      DEFINITIONS PRTLIGHT_CLI="$<TARGET_FILE:prtlight_cli>"
                                  PRTLIGHT_FUZZ_REGRESSIONS="${PROJECT_SOURCE_DIR}/fuzz/regressions")
if(TARGET prtlight_cli_tests)
  add_dependencies(prtlight_cli_tests prtlight_cli)
endif()
