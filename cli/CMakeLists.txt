# cli: the `kinedex` command. Uses every library; nothing uses it.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_compile_options(${KINEDEX_FRONT_END_OPTIMIZATION})
# Everything but main.cpp as a library: the command links it, and so do the tests and fuzz
# harnesses that call the server's handlers directly (tests/test_http*.cpp, fuzz_http).
add_library(kinedex_cli STATIC suggest.cpp options.cpp bitmap_font.cpp raster.cpp feature_png.cpp cmd_features.cpp cmd_sim.cpp cmd_index.cpp cmd_query.cpp cmd_patterns.cpp cmd_eval.cpp progress.cpp live.cpp osc_targets.cpp interrupt.cpp cmd_replay.cpp cmd_devices.cpp cmd_send.cpp cmd_record.cpp cmd_rig.cpp
  library_json.cpp event_hub.cpp serve_live.cpp serve_library.cpp http_guard.cpp http_server.cpp serve_api.cpp page_server.cpp cmd_serve.cpp
  show_session.cpp show_control.cpp show_api.cpp show_takes_api.cpp cmd_show.cpp)
target_include_directories(kinedex_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(kinedex_cli PRIVATE KINEDEX_VERSION="${PROJECT_VERSION}"
  KINEDEX_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
target_link_libraries(kinedex_cli PUBLIC kinedex_core kinedex_stream kinedex_midi kinedex_drivers kinedex_sim CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt PNG::PNG Threads::Threads PkgConfig::HTTPLIB PkgConfig::LIBLO)
# GCC 12 with ASan's instrumentation warns falsely inside fmt (-Wstringop-overflow on
# fill_t, reached from fmt::join of the take's numbers): a warning there, not an error.
if(KINEDEX_SANITIZE STREQUAL "address" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(show_takes_api.cpp PROPERTIES COMPILE_OPTIONS -Wno-error=stringop-overflow)
endif()
add_executable(kinedex main.cpp)
target_compile_definitions(kinedex PRIVATE KINEDEX_VERSION="${PROJECT_VERSION}")
target_link_libraries(kinedex PRIVATE kinedex_cli)
set_target_properties(kinedex PROPERTIES EXPORT_NAME kinedex)
install(TARGETS kinedex EXPORT kinedexTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The web pages (kinedex serve), beside the command.
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/kinedex/web)
# In batches of six (KINEDEX_UNITY_BUILD); httplib.h brings <resolv.h>, whose `_res` macro
# breaks Eigen's headers included after it, so the server's file compiles on its own.
set_target_properties(kinedex_cli PROPERTIES UNITY_BUILD ${KINEDEX_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 6)
set_source_files_properties(http_server.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
