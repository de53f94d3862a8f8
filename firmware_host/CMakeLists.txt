# firmware_host: the host side of the sensor protocol. Uses core.
add_library(kinedex_firmware_host protocol.cpp device_skeleton.cpp)
target_include_directories(kinedex_firmware_host PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kinedex_firmware_host PUBLIC kinedex_core PRIVATE ZLIB::ZLIB)
