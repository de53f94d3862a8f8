# sim: synthetic humanoid motion with labelled actions. Uses core.
add_library(kinedex_sim humanoid.cpp sim_device.cpp)
target_include_directories(kinedex_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kinedex_sim PUBLIC kinedex_core kinedex_firmware_host PRIVATE fmt::fmt)
