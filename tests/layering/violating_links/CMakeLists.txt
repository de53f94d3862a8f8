# A stream library that links the offline room, for the test that the link rule
# (cmake/kinedex_link_rules.cmake) refuses it. Configured, never built.
cmake_minimum_required(VERSION 3.21)
project(kinedex_violating_links LANGUAGES NONE)
include(${KINEDEX_SOURCE_DIR}/cmake/kinedex_link_rules.cmake)
add_library(kinedex_core_runtime INTERFACE)
add_library(kinedex_core_offline INTERFACE)
target_link_libraries(kinedex_core_offline INTERFACE kinedex_core_runtime)
add_library(kinedex_core INTERFACE)
target_link_libraries(kinedex_core INTERFACE kinedex_core_offline)
add_library(kinedex_stream INTERFACE)
target_link_libraries(kinedex_stream INTERFACE kinedex_core)
kinedex_links_within(kinedex_stream kinedex_core_runtime)
