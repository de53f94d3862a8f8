# The installed package: kinedexConfig.cmake (find_package(kinedex) with its kinedex::
# targets, finding their dependencies itself), its version file, kinedex.pc (everything) and
# kinedex-COMPONENT.pc per component of find_package (each requiring only what it needs).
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

# kinedex_component_pc(COMPONENT WHAT REQUIRES LIBS): kinedex-COMPONENT.pc. REQUIRES names
# the other packages (kinedex's components among them), LIBS the component's own archive and
# the flags of what has no pkg-config file (Threads). The archives are static: what they
# use goes in Requires, not Requires.private, so that `pkg-config --libs` links.
function(kinedex_component_pc component what requires libs)
  set(KINEDEX_PC_COMPONENT ${component})
  set(KINEDEX_PC_WHAT "${what}")
  set(KINEDEX_PC_REQUIRES "${requires}")
  set(KINEDEX_PC_LIBS "${libs}")
  configure_file(${PROJECT_SOURCE_DIR}/cmake/kinedex_component.pc.in ${PROJECT_BINARY_DIR}/kinedex-${component}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/kinedex-${component}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endfunction()
# The same components and uses as kinedexConfig.cmake.in's (Boost.Lockfree is header-only
# and has no pkg-config file: its headers are the system's).
kinedex_component_pc(runtime "the per-frame path (features, matchers)" "eigen3" "-lkinedex_core_runtime")
kinedex_component_pc(offline "files, the index, queries, learning" "kinedex-runtime fmt nlohmann_json zlib"
                     "-lkinedex_core_offline -pthread")
kinedex_component_pc(core "both rooms of core" "kinedex-offline" "")
kinedex_component_pc(stream "the live pipeline" "kinedex-runtime fmt nlohmann_json liblo" "-lkinedex_stream -pthread")
kinedex_component_pc(midi "MIDI out" "kinedex-stream rtmidi jack" "-lkinedex_midi")
kinedex_component_pc(firmware_host "the sensor protocol's host side" "kinedex-runtime zlib" "-lkinedex_firmware_host")
kinedex_component_pc(drivers "frame sources (files, devices, network senders)"
                     "kinedex-stream kinedex-firmware_host kinedex-offline fmt simdjson libusb-1.0 hidapi-hidraw"
                     "-lkinedex_drivers")
kinedex_component_pc(sim "simulated performers and devices" "kinedex-offline kinedex-firmware_host fmt nlohmann_json liblo"
                     "-lkinedex_sim")
