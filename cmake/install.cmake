# Install rules and the exported CMake package screwdem (included from the top-level CMakeLists).
#   find_package(screwdem 0.1 REQUIRED)
#   target_link_libraries(app PRIVATE screwdem::screwdem)
# Targets: screwdem::<module> for each module library, screwdem::screwdem (all of them),
# screwdem::cli (the command-line program). The dependencies of the installed targets are found
# again in screwdemConfig.cmake with find_dependency.
include(CMakePackageConfigHelpers)

set(SCREWDEM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/screwdem
    CACHE STRING "Where screwdemConfig.cmake is installed, relative to the prefix")

get_property(screwdem_module_targets GLOBAL PROPERTY screwdem_modules)
install(TARGETS screwdem_options ${screwdem_module_targets} screwdem_all screwdem
        EXPORT screwdemTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set_target_properties(screwdem_options PROPERTIES EXPORT_NAME options)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/screwdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT screwdemTargets NAMESPACE screwdem:: DESTINATION ${SCREWDEM_INSTALL_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/screwdemConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/screwdemConfig.cmake
                              INSTALL_DESTINATION ${SCREWDEM_INSTALL_CMAKEDIR})
# 0.x: minor versions may break the API, so a request for 0.1 accepts 0.1.z only.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/screwdemConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/screwdemConfig.cmake ${PROJECT_BINARY_DIR}/screwdemConfigVersion.cmake
        DESTINATION ${SCREWDEM_INSTALL_CMAKEDIR})
