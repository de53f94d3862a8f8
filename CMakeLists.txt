cmake_minimum_required(VERSION 3.20)
project(kinedex VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The instruction set: on x86-64, x86-64-v2 (2008 on: SSE4.2 and POPCNT) by default. The
# pattern matcher counts mismatches with popcount, which the baseline x86-64 turns into a
# library call per template cell; SSE4.1 also lets Eigen vectorize forward kinematics
# better. -DKINEDEX_ARCH=native for the machine at hand, or empty for the compiler's default.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(KINEDEX_ARCH "x86-64-v2" CACHE STRING "-march for the build (empty: the compiler's default)")
else()
  set(KINEDEX_ARCH "" CACHE STRING "-march for the build (empty: the compiler's default)")
endif()
if(KINEDEX_ARCH)
  add_compile_options(-march=${KINEDEX_ARCH})
endif()

set(KINEDEX_SANITIZE "" CACHE STRING "Build with a sanitizer: address (ASan+UBSan), thread, or empty for none")
set_property(CACHE KINEDEX_SANITIZE PROPERTY STRINGS "" address thread)
option(KINEDEX_FUZZ "Build the fuzz harnesses with libFuzzer (Clang; scripts/test.sh --fuzz)" OFF)
add_compile_options(-Wall -Wextra -Werror)
# No fused multiply-add contraction: offline code runs vectorized over frames and live code
# one frame at a time, and both must round alike (bit-identical features and hits).
add_compile_options(-ffp-contract=off)
if(KINEDEX_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
elseif(KINEDEX_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
# Libraries without a CMake package, found once here (their imported targets are then
# visible in every folder below).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)

# Library targets, one per folder; dependencies point one way (see each folder's README).
add_subdirectory(core)
add_subdirectory(stream)
add_subdirectory(firmware_host)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(cli)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  add_subdirectory(tests/fuzz)
endif()

option(KINEDEX_BENCH "Build the benchmarks" ON)
if(KINEDEX_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
