add_executable(prtlight_cli prtlight.cpp)
set_target_properties(prtlight_cli PROPERTIES OUTPUT_NAME prtlight)
target_link_libraries(prtlight_cli PRIVATE prtlight::runtime prtlight::io prtlight::gl prtlight::cpu_ref prtlight::bake CLI11::CLI11
                                           nlohmann_json::nlohmann_json prtlight_warnings)
