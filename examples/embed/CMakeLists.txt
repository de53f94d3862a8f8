# A project of its own that uses kinedex: from its installed package (find_package), or
# from its source tree as a subdirectory (-DKINEDEX_SOURCE_DIR=...). It sets no C++
# standard: the kinedex:: targets carry theirs.
cmake_minimum_required(VERSION 3.21)
project(kinedex_embed_example LANGUAGES CXX)

set(KINEDEX_SOURCE_DIR "" CACHE PATH "kinedex's source tree, built as a subdirectory (empty: find_package)")
if(KINEDEX_SOURCE_DIR)
  add_subdirectory(${KINEDEX_SOURCE_DIR} kinedex)
else()
  find_package(kinedex 0.1 REQUIRED)
endif()

add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE kinedex::drivers)
