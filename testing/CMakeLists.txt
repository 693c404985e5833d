# prtlight::testing: what tests and bench reports share (image diffs, quadrature, Monte Carlo
# truths, test scenes). Built only for them; not installed.
add_library(prtlight_testing src/image_diff.cpp src/fixtures.cpp)
add_library(prtlight::testing ALIAS prtlight_testing)
target_include_directories(prtlight_testing PUBLIC include)
target_link_libraries(prtlight_testing PUBLIC prtlight_lighting prtlight_scene PRIVATE prtlight_warnings)
