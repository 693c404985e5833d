# The installed package: every module library (prtlight_module appends them), their public
# headers, and the GLSL library (gpu/shaders plus the generated files). Test support, internal/
# headers and the GLSL generator stay in the build tree. gl/ is installed only when built, so a
# GL-free build installs a GL-free package.
include(CMakePackageConfigHelpers)

get_property(install_targets GLOBAL PROPERTY PRTLIGHT_INSTALL_TARGETS)
get_property(install_headers GLOBAL PROPERTY PRTLIGHT_INSTALL_HEADERS)
install(TARGETS ${install_targets} EXPORT prtlightTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${install_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The GLSL library, for applications that compile it themselves (docs/gl.md).
install(DIRECTORY gpu/shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/prtlight/shaders FILES_MATCHING PATTERN "*.glsl")
install(FILES ${PRTLIGHT_GENERATED_GLSL} DESTINATION ${CMAKE_INSTALL_DATADIR}/prtlight/shaders)
# The host-app example (docs/host-app.md), to copy into an empty folder and build against the
# prefix; install_consumer builds this installed copy.
if(PRTLIGHT_BUILD_GL)
  install(FILES samples/host_app/CMakeLists.txt samples/host_app/main.cpp
          DESTINATION ${CMAKE_INSTALL_DATADIR}/prtlight/examples/host_app)
endif()
if(TARGET prtlight_cli)
  install(TARGETS prtlight_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(TARGETS prtlight_cli_impl prtlight_cli_light LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/prtlight)
endif()

set(PRTLIGHT_WITH_BAKE ${PRTLIGHT_BUILD_BAKE})
install(EXPORT prtlightTargets NAMESPACE prtlight:: FILE prtlightTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/prtlight)
configure_package_config_file(cmake/prtlightConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/prtlightConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/prtlight)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/prtlightConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/prtlightConfig.cmake
              cmake/prtlightFixOpenImageIO.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/prtlightConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/prtlight)
