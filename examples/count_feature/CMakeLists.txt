# The offline face of kinedex from its installed package: find_package asks for the offline
# component alone, which needs none of the live path's libraries (liblo, libusb, hidapi).
cmake_minimum_required(VERSION 3.21)
project(kinedex_count_feature_example LANGUAGES CXX)

find_package(kinedex 0.1 REQUIRED COMPONENTS offline)
foreach(live IN ITEMS PkgConfig::LIBLO PkgConfig::LIBUSB PkgConfig::HIDAPI Boost::headers)
  if(TARGET ${live})
    message(FATAL_ERROR "find_package(kinedex COMPONENTS offline) found ${live}, which only the live path needs")
  endif()
endforeach()

add_executable(count_feature main.cpp)
target_link_libraries(count_feature PRIVATE kinedex::core_offline)
