include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS skelsym EXPORT skelsymTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/skelsym DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
install(EXPORT skelsymTargets NAMESPACE skelsym::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skelsym)
configure_package_config_file(cmake/skelsymConfig.cmake.in
        ${CMAKE_CURRENT_BINARY_DIR}/skelsymConfig.cmake
        INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skelsym)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/skelsymConfigVersion.cmake
        COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/skelsymConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/skelsymConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skelsym)
