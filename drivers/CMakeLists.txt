# drivers: frame sources (file replay; device transports later). Uses stream.
add_library(kinedex_drivers file_replay.cpp)
target_include_directories(kinedex_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kinedex_drivers PUBLIC kinedex_stream)
