# Fuzz harnesses. With KINEDEX_FUZZ (Clang): libFuzzer executables (scripts/test.sh
# --fuzz SECONDS runs them). Otherwise: the same harnesses with a replay driver, run by
# ctest over their seeds and regression inputs and a few seconds of random changes, so
# that the default build keeps them compiling and exercises every earlier finding.
add_compile_options(${KINEDEX_TEST_OPTIMIZATION})
set(fuzz_harnesses bvh asf amc index index_resealed pattern device_uri protocol vmc axis http xsens rokoko natnet)
set(fuzz_libs_bvh kinedex_core)
set(fuzz_libs_asf kinedex_core)
set(fuzz_libs_amc kinedex_core)
set(fuzz_libs_index kinedex_core)
set(fuzz_libs_index_resealed kinedex_core ZLIB::ZLIB)
set(fuzz_libs_pattern kinedex_core)
set(fuzz_libs_device_uri kinedex_drivers)
set(fuzz_libs_protocol kinedex_firmware_host)
set(fuzz_libs_vmc kinedex_drivers)
set(fuzz_libs_axis kinedex_drivers)
set(fuzz_libs_http kinedex_cli kinedex_sim)
set(fuzz_libs_xsens kinedex_drivers)
set(fuzz_libs_rokoko kinedex_drivers)
set(fuzz_libs_natnet kinedex_drivers)

# Seeds: the real data beside the repository (never copied into it), and the test's own.
set(shared_data ${PROJECT_SOURCE_DIR}/../shared/data)
set(fuzz_seeds_bvh ${shared_data}/bvh-zoo)
set(fuzz_seeds_asf ${shared_data}/hdm05)
set(fuzz_seeds_amc ${CMAKE_CURRENT_BINARY_DIR}/seeds/amc)
set(fuzz_seeds_index ${CMAKE_CURRENT_BINARY_DIR}/seeds/index)
set(fuzz_seeds_index_resealed ${CMAKE_CURRENT_BINARY_DIR}/seeds/index)
set(fuzz_seeds_pattern ${CMAKE_CURRENT_BINARY_DIR}/seeds/pattern)
set(fuzz_seeds_device_uri ${CMAKE_CURRENT_SOURCE_DIR}/seeds/device_uri)
set(fuzz_seeds_protocol ${CMAKE_CURRENT_BINARY_DIR}/seeds/protocol)
set(fuzz_seeds_vmc ${CMAKE_CURRENT_SOURCE_DIR}/seeds/vmc)
set(fuzz_seeds_axis ${CMAKE_CURRENT_SOURCE_DIR}/seeds/axis)
set(fuzz_seeds_http ${CMAKE_CURRENT_SOURCE_DIR}/seeds/http)
set(fuzz_seeds_xsens ${CMAKE_CURRENT_SOURCE_DIR}/seeds/xsens)
set(fuzz_seeds_rokoko ${CMAKE_CURRENT_SOURCE_DIR}/seeds/rokoko)
set(fuzz_seeds_natnet ${CMAKE_CURRENT_SOURCE_DIR}/seeds/natnet)

# The replay driver, compiled once and linked into every harness.
if(NOT KINEDEX_FUZZ)
  add_library(fuzz_replay_main OBJECT replay_main.cpp)
  target_include_directories(fuzz_replay_main PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_replay_main PRIVATE kinedex_core_runtime)
endif()
foreach(h IN LISTS fuzz_harnesses)
  if(KINEDEX_FUZZ)
    add_executable(fuzz_${h} fuzz_${h}.cpp)
    target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${h} fuzz_${h}.cpp $<TARGET_OBJECTS:fuzz_replay_main>)
    add_test(NAME Fuzz.${h}
             COMMAND fuzz_${h} --seconds 2 ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h} ${fuzz_seeds_${h}})
    set_tests_properties(Fuzz.${h} PROPERTIES DEPENDS Fuzz.make_seeds PASS_REGULAR_EXPRESSION "runs, no finding")
  endif()
  target_include_directories(fuzz_${h} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${h} PRIVATE ${fuzz_libs_${h}})
  set_target_properties(fuzz_${h} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()

# Seeds made with the command itself: sim motion as ASF+AMC, an index, a pattern.
add_test(NAME Fuzz.make_seeds
         COMMAND ${CMAKE_COMMAND} -DKINEDEX=$<TARGET_FILE:kinedex> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/seeds
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cmake)
