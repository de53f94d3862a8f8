cmake_minimum_required(VERSION 3.21)
project(kinedex VERSION 0.1.0 LANGUAGES CXX)

# The libraries carry cxx_std_20 themselves (a consumer needs no setting of its own); these
# are the project's own defaults, in its own directories only.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Static libraries that a Python module (a shared object) can link too. Without semantic
# interposition, position-independent code still inlines and propagates across a file's
# functions as other code does (with it, GCC may assume any global function is replaced at
# load time).
if(NOT DEFINED CMAKE_POSITION_INDEPENDENT_CODE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_compile_options(-fno-semantic-interposition)
endif()
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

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
# Warnings are errors in kinedex's own builds; a project that adds kinedex as a
# subdirectory (perhaps with a newer compiler) gets them as warnings.
option(KINEDEX_WERROR "Treat warnings as errors" ${PROJECT_IS_TOP_LEVEL})
add_compile_options(-Wall -Wextra)
if(KINEDEX_WERROR)
  add_compile_options(-Werror)
endif()
# No fused multiply-add contraction: offline code runs vectorized over frames and live code
# one frame at a time, and both must round alike (bit-identical features and hits).
add_compile_options(-ffp-contract=off)
# Assertions (the preconditions, as asserts) in a Release build: on in the sanitizer and
# fuzz builds, which exist to find what the default build does not check.
if(KINEDEX_SANITIZE OR KINEDEX_FUZZ)
  set(_kinedex_asserts_default ON)
else()
  set(_kinedex_asserts_default OFF)
endif()
option(KINEDEX_ASSERTS "Compile assert()s in whatever the build type (-UNDEBUG)" ${_kinedex_asserts_default})
if(KINEDEX_ASSERTS)
  add_compile_options(-UNDEBUG)
endif()
# Build time: code whose speed no benchmark measures is optimised less in a Release build,
# while the libraries and the benchmarks keep -O3: the command and the Python module at -O2,
# the tests' own code at -O1. Floating point rounds alike at every level (no fast-math, no
# contraction), so features and hits stay bit for bit (docs/design.md, "Build time").
set(KINEDEX_FRONT_END_OPTIMIZATION $<$<CONFIG:Release>:-O2>)
set(KINEDEX_TEST_OPTIMIZATION $<$<CONFIG:Release>:-O1>)
# And the command, the Python module and the tests (not the libraries) compile in batches of
# files (a unity build): the headers they share (JSON, CLI11, gtest, Eigen) are parsed and
# their templates instantiated once a batch, not once a file.
option(KINEDEX_UNITY_BUILD "Compile the command, the Python module and the tests in batches" ON)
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
# Rokoko Studio's JSON datagrams (drivers/rokoko_decoder.cpp): simdjson's On-Demand API.
find_package(simdjson 3 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
# Boost.Lockfree (header-only) is in stream's public headers (pose_tap.hpp, queue_port.hpp).
find_package(Boost 1.65 REQUIRED CONFIG)
# Libraries without a CMake package, found once here (their imported targets are then
# visible in every folder below).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
# MIDI out (stream/midi_sink.hpp): RtMidi, and JACK's client library to tell whether a JACK
# server runs.
pkg_check_modules(RTMIDI REQUIRED IMPORTED_TARGET rtmidi)
pkg_check_modules(JACK REQUIRED IMPORTED_TARGET jack)

# Library targets, one per folder; dependencies point one way (see each folder's README).
# Headers are included by their installed name, <kinedex/FOLDER/...>, inside the project
# too: the build's include directory maps kinedex/ to this tree.
include(GNUInstallDirs)
include(cmake/kinedex_library.cmake)
add_subdirectory(core)
add_subdirectory(stream)
add_subdirectory(firmware_host)
add_subdirectory(drivers)
add_subdirectory(sim)
# The live pipeline and the device host link core/runtime alone (tests/layering checks
# the includes).
include(cmake/kinedex_link_rules.cmake)
kinedex_links_within(kinedex_stream kinedex_core_runtime)
kinedex_links_within(kinedex_firmware_host kinedex_core_runtime)
kinedex_links_within(kinedex_midi kinedex_stream kinedex_core_runtime)

# The command, and what only kinedex's own build has: tests, benchmarks, fuzz harnesses.
option(KINEDEX_BUILD_CLI "Build the kinedex command" ${PROJECT_IS_TOP_LEVEL})
if(KINEDEX_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  find_package(PNG REQUIRED)
  add_subdirectory(cli)
endif()

option(KINEDEX_PYTHON "Build the Python module (pybind11), when Python and pybind11 are found" ${PROJECT_IS_TOP_LEVEL})
if(KINEDEX_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "kinedex: no Python module (needs python3-dev and pybind11-dev)")
  endif()
endif()

include(cmake/kinedex_package.cmake)

if(PROJECT_IS_TOP_LEVEL)
  include(CTest)
  if(BUILD_TESTING)
    find_package(GTest REQUIRED)
    add_subdirectory(tests)
    add_subdirectory(tests/fuzz)
    # The package as others build it: not in sanitizer builds, whose archives need the
    # sanitizers' runtimes in every consumer (and in Python).
    if(NOT KINEDEX_SANITIZE)
      add_subdirectory(examples)
    endif()
  endif()
  option(KINEDEX_BENCH "Build the benchmarks" ON)
  if(KINEDEX_BENCH)
    find_package(benchmark REQUIRED)
    add_subdirectory(bench)
  endif()
endif()
