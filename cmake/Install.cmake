include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS prtlight_runtime prtlight_io prtlight_gl prtlight_glad prtlight_cpu_ref prtlight_bake EXPORT prtlightTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY runtime/include/prtlight gl/include/prtlight cpu_ref/include/prtlight bake/include/prtlight
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The GLSL library, for applications that compile it themselves (docs/gl.md).
install(DIRECTORY gl/shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/prtlight/shaders FILES_MATCHING PATTERN "*.glsl")
if(PRTLIGHT_BUILD_TOOLS)
  install(TARGETS prtlight_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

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
