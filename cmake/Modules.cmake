# prtlight_module(<name> SOURCES ... [PUBLIC ...] [PRIVATE ...]): one library per folder, as
# prtlight::<name>, with its public headers in <folder>/include/prtlight/<name>/. The folder's
# private headers (internal/) reach other modules through prtlight_internal, never the install.
function(prtlight_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(prtlight_${name} ${M_SOURCES})
  add_library(prtlight::${name} ALIAS prtlight_${name})
  set_target_properties(prtlight_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME prtlight_${name})
  target_include_directories(prtlight_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(prtlight_${name} PUBLIC ${M_PUBLIC}
    PRIVATE ${M_PRIVATE} $<BUILD_INTERFACE:prtlight_internal> $<BUILD_INTERFACE:prtlight_warnings>)
  target_compile_features(prtlight_${name} PUBLIC cxx_std_20)
  set_property(GLOBAL APPEND PROPERTY PRTLIGHT_INSTALL_TARGETS prtlight_${name})
  set_property(GLOBAL APPEND PROPERTY PRTLIGHT_INSTALL_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/include/prtlight)
endfunction()

# prtlight_module_tests(<name> SOURCES ... LIBS ...): the folder's tests (tests/*_test.cpp beside
# the code) as one GoogleTest binary prtlight_<name>_tests that links only LIBS.
function(prtlight_module_tests name)
  if(NOT PRTLIGHT_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;DEFINITIONS" ${ARGN})
  add_executable(prtlight_${name}_tests ${T_SOURCES})
  target_link_libraries(prtlight_${name}_tests PRIVATE ${T_LIBS} prtlight::testing GTest::gtest_main
                                                      prtlight_internal)
  target_compile_definitions(prtlight_${name}_tests PRIVATE ${T_DEFINITIONS})
  gtest_discover_tests(prtlight_${name}_tests DISCOVERY_TIMEOUT 60)
  set_property(GLOBAL APPEND PROPERTY PRTLIGHT_TEST_TARGETS prtlight_${name}_tests)
endfunction()
