# The CLI: main.cpp holds the table of subcommands, commands/ one file per subcommand.
add_executable(prtlight_cli main.cpp cli_util.cpp
  commands/light.cpp commands/project.cpp commands/rotate.cpp commands/eval.cpp
  commands/irradiance_map.cpp commands/export.cpp commands/haar.cpp commands/bake.cpp
  commands/merge.cpp commands/probe.cpp commands/info.cpp commands/render.cpp)
target_include_directories(prtlight_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(prtlight_cli PROPERTIES OUTPUT_NAME prtlight)
target_link_libraries(prtlight_cli PRIVATE prtlight::runtime prtlight::io prtlight::cpu_ref prtlight::bake prtlight::reference prtlight::gl
                                           CLI11::CLI11 nlohmann_json::nlohmann_json prtlight_warnings)

# The CLI as users run it: exit codes, messages, files written.
prtlight_module_tests(cli SOURCES tests/cli_test.cpp
                      LIBS prtlight::io prtlight::testing nlohmann_json::nlohmann_json
                      DEFINITIONS PRTLIGHT_CLI="$<TARGET_FILE:prtlight_cli>")
if(TARGET prtlight_cli_tests)
  add_dependencies(prtlight_cli_tests prtlight_cli)
endif()
