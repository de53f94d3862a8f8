# bench: Google Benchmark, JSON output with --benchmark_format=json.
add_executable(kinedex_bench bench_main.cpp bench_stream.cpp bench_live_input.cpp bench_eval.cpp bench_midi.cpp bench_performers.cpp
  ${PROJECT_SOURCE_DIR}/tests/jack_fixtures.cpp)
target_include_directories(kinedex_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(kinedex_bench PRIVATE KINEDEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(kinedex_bench PRIVATE kinedex_core kinedex_stream kinedex_drivers kinedex_firmware_host kinedex_sim kinedex_midi benchmark::benchmark PkgConfig::LIBLO PkgConfig::JACK nlohmann_json::nlohmann_json simdjson::simdjson)
