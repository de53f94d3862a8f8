# The installed package: kinedexConfig.cmake (find_package(kinedex) with its kinedex::
# targets, finding their dependencies itself), its version file, and kinedex.pc.
include(CMakePackageConfigHelpers)
set(KINEDEX_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kinedex)
install(EXPORT kinedexTargets NAMESPACE kinedex:: DESTINATION ${KINEDEX_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/kinedexConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/kinedexConfig.cmake INSTALL_DESTINATION ${KINEDEX_CMAKE_DIR})
# 0.x: a minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/kinedexConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/kinedexConfig.cmake ${PROJECT_BINARY_DIR}/kinedexConfigVersion.cmake
        DESTINATION ${KINEDEX_CMAKE_DIR})
# kinedex.pc finds the prefix from where it lies (the prefix given to cmake --install).
file(RELATIVE_PATH KINEDEX_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${PROJECT_SOURCE_DIR}/cmake/kinedex.pc.in ${PROJECT_BINARY_DIR}/kinedex.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/kinedex.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
