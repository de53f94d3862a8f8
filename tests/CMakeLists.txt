# Tests (GoogleTest, RapidCheck). Real-data tests look for ../shared/data and skip without it.
find_package(rapidcheck REQUIRED)
add_compile_options(${KINEDEX_TEST_OPTIMIZATION})

# What several test programs share, compiled once: the data and command helpers, and the
# live fixtures with the socket waits and the allocation counter (which replaces the
# global operator new).
add_library(kinedex_test_support OBJECT test_support.cpp)
add_library(kinedex_live_test_support OBJECT live_fixtures.cpp socket_waits.cpp alloc_counter.cpp)
foreach(support kinedex_test_support kinedex_live_test_support)
  target_include_directories(${support} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${support} PUBLIC KINEDEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KINEDEX_BINARY="$<TARGET_FILE:kinedex>")
endforeach()
target_link_libraries(kinedex_test_support PUBLIC kinedex_core GTest::gtest)
target_link_libraries(kinedex_live_test_support PUBLIC kinedex_test_support kinedex_stream kinedex_sim)

add_executable(kinedex_tests
  stream_fixtures.cpp test_frame_stage.cpp test_index_file_hostile.cpp test_hostile_files.cpp test_features_poses.cpp test_template_features.cpp test_invariance.cpp test_formats.cpp test_bad_input.cpp test_dtw_classifier.cpp test_osc.cpp test_cli_manners.cpp test_live_input.cpp test_live_cli.cpp test_rigs.cpp test_segmentation.cpp test_real_data.cpp test_cli.cpp test_index.cpp test_patterns.cpp test_stream.cpp test_protocol.cpp test_kinematics_blocks.cpp test_feature_blocks.cpp test_mt_matcher.cpp test_bvh_pieces.cpp test_segment_patterns.cpp test_pattern_swap.cpp test_keyframes.cpp test_doorbell.cpp test_least_work.cpp test_network_limits.cpp test_vmc_layouts.cpp test_direction_features.cpp test_pattern_choice.cpp test_eval.cpp test_checks.cpp test_xsens.cpp test_xsens_cli.cpp test_progress_reading.cpp test_rokoko.cpp test_rokoko_cli.cpp test_vmc_sender.cpp test_natnet.cpp test_natnet_cli.cpp test_mirror_negatives.cpp test_pattern_hand_off.cpp test_performers.cpp test_performers_cli.cpp test_pattern_kind.cpp test_gait_features.cpp test_quick_steps.cpp test_examples_alone.cpp)
target_sources(kinedex_tests PRIVATE test_column_choice.cpp test_kernel_drops.cpp test_examples_agree_exactly.cpp test_examples_walked.cpp
  test_forearm_swing.cpp test_threshold_gap.cpp test_summary_figures.cpp test_two_performers.cpp test_rokoko_fast_reader.cpp)
# Compiled in batches (KINEDEX_UNITY_BUILD, a unity build: the headers parsed and their
# templates instantiated once a batch, not once a file; docs/design.md "Build time, second
# pass"). Each batch holds files that share no name in their anonymous namespaces; a file in
# no batch compiles on its own.
set(kinedex_test_batches
  "test_hostile_files.cpp test_live_cli.cpp test_pattern_swap.cpp test_protocol.cpp test_segment_patterns.cpp test_xsens.cpp"
  "test_cli.cpp test_index_file_hostile.cpp test_live_input.cpp test_network_limits.cpp test_osc.cpp test_pattern_kind.cpp"
  "test_bad_input.cpp test_checks.cpp test_direction_features.cpp test_rokoko.cpp test_xsens_cli.cpp"
  "stream_fixtures.cpp test_examples_alone.cpp test_frame_stage.cpp test_gait_features.cpp test_rokoko_cli.cpp test_vmc_sender.cpp"
  "test_examples_agree_exactly.cpp test_features_poses.cpp test_natnet.cpp test_natnet_cli.cpp test_quick_steps.cpp test_template_features.cpp"
  "test_cli_manners.cpp test_dtw_classifier.cpp test_formats.cpp test_invariance.cpp test_performers.cpp test_performers_cli.cpp"
  "test_index.cpp test_patterns.cpp test_real_data.cpp test_rigs.cpp test_segmentation.cpp test_stream.cpp"
  "test_bvh_pieces.cpp test_doorbell.cpp test_feature_blocks.cpp test_keyframes.cpp test_kinematics_blocks.cpp test_mt_matcher.cpp"
  "test_eval.cpp test_least_work.cpp test_pattern_choice.cpp test_pattern_hand_off.cpp test_progress_reading.cpp test_vmc_layouts.cpp"
  "test_column_choice.cpp test_forearm_swing.cpp test_kernel_drops.cpp test_mirror_negatives.cpp")
set(batch 0)
foreach(files IN LISTS kinedex_test_batches)
  string(REPLACE " " ";" files "${files}")
  set_source_files_properties(${files} PROPERTIES UNITY_GROUP tests_${batch})
  math(EXPR batch "${batch} + 1")
endforeach()
set_target_properties(kinedex_tests PROPERTIES UNITY_BUILD ${KINEDEX_UNITY_BUILD} UNITY_BUILD_MODE GROUP)
target_link_libraries(kinedex_tests PRIVATE kinedex_test_support kinedex_live_test_support kinedex_core kinedex_stream kinedex_firmware_host kinedex_drivers kinedex_sim GTest::gtest_main rapidcheck PkgConfig::LIBLO ZLIB::ZLIB)
add_dependencies(kinedex_tests kinedex)
include(GoogleTest)
gtest_discover_tests(kinedex_tests DISCOVERY_TIMEOUT 60)

# MIDI out against a JACK server of the tests' own (jackd, the dummy driver, a name of its
# own per test) and a JACK MIDI receiver written with libjack (jack_fixtures.hpp); skipped,
# saying so, where jackd is not installed.
add_executable(kinedex_midi_tests test_midi.cpp test_midi_cli.cpp jack_fixtures.cpp)
target_link_libraries(kinedex_midi_tests PRIVATE kinedex_test_support kinedex_live_test_support kinedex_core kinedex_midi kinedex_stream kinedex_drivers kinedex_sim
  GTest::gtest_main PkgConfig::JACK PkgConfig::LIBLO)
add_dependencies(kinedex_midi_tests kinedex)
gtest_discover_tests(kinedex_midi_tests DISCOVERY_TIMEOUT 60)

# The cues' receivers for a test run as a script (a JACK server and MIDI receiver, a liblo
# server; tests/cue_receivers.cpp), and the whole show driven from its page in headless
# chromium against them (tests/web/test_whole_show.py, issue 35's "Done when").
add_executable(kinedex_cue_receivers cue_receivers.cpp jack_fixtures.cpp)
target_include_directories(kinedex_cue_receivers PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(kinedex_cue_receivers PRIVATE PkgConfig::JACK PkgConfig::LIBLO nlohmann_json::nlohmann_json
  Threads::Threads)

# The web server's rules and answers, called directly (cli/http_guard.hpp, cli/serve_api.hpp).
add_executable(kinedex_http_tests test_http_guard.cpp)
target_link_libraries(kinedex_http_tests PRIVATE kinedex_cli GTest::gtest_main)
gtest_discover_tests(kinedex_http_tests DISCOVERY_TIMEOUT 60)

# The folders' dependency rules, checked on the includes (and the check shown to refuse a
# tree that breaks them).
set(layering_check ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.cmake)
add_test(NAME Layering.EveryIncludeFollowsTheRules COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${layering_check})
add_test(NAME Layering.ABreakIsRefusedByName
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layering/violating -P ${layering_check})
set_tests_properties(Layering.ABreakIsRefusedByName PROPERTIES PASS_REGULAR_EXPRESSION
  "core/runtime/bad.hpp:3: core/runtime does no I/O.*core/runtime/bad.hpp:5: core/runtime may not include core/offline/index.hpp.*core/offline/public.hpp:3: a public header includes core/offline/detail/decimal_sse.hpp.*stream/bad.cpp:2: stream may not include drivers/file_replay.hpp.*stream/bad.cpp:4: a library header is included as .kinedex/core/offline/index.hpp.*stream/offline.hpp:3: stream may not include core/offline/poses.hpp.*firmware_host/offline.hpp:3: firmware_host may not include core/offline/poses.hpp.*8 include.s. break")
# The same rule for the link graph (cmake/kinedex_link_rules.cmake): a stream or a
# firmware_host library that links the offline room is refused when configured.
add_test(NAME Layering.AStreamLinkingOfflineIsRefused
         COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/layering/violating_links
                 -B ${CMAKE_CURRENT_BINARY_DIR}/layering_violating_links -DKINEDEX_SOURCE_DIR=${PROJECT_SOURCE_DIR})
set_tests_properties(Layering.AStreamLinkingOfflineIsRefused PROPERTIES PASS_REGULAR_EXPRESSION
  "kinedex_stream links kinedex_core; it may link only kinedex_core_runtime")
add_test(NAME Layering.AFirmwareHostLinkingOfflineIsRefused
         COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/layering/violating_links
                 -B ${CMAKE_CURRENT_BINARY_DIR}/layering_violating_links_firmware_host
                 -DKINEDEX_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DVIOLATOR=firmware_host)
set_tests_properties(Layering.AFirmwareHostLinkingOfflineIsRefused PROPERTIES PASS_REGULAR_EXPRESSION
  "kinedex_firmware_host links kinedex_core; it may link only[^a-z]+kinedex_core_runtime")

# kinedex serve's pages in Debian's headless chromium, and its endpoints against the
# command's own JSON (tests/web/test_web.py; the test command installs chromium). The
# pages' screenshots land in the build's screenshots/ (scripts/screenshots.sh puts them in
# docs/screenshots/).
find_program(KINEDEX_TEST_PYTHON3 python3 REQUIRED)
set(KINEDEX_SCREENSHOT_DIR ${CMAKE_BINARY_DIR}/screenshots CACHE PATH "Where the web tests save the pages' screenshots")
file(MAKE_DIRECTORY ${KINEDEX_SCREENSHOT_DIR})
foreach(web_case endpoints library live flood learn performers first_performer hostile limits crossorigin)
  add_test(NAME Web.${web_case}
           COMMAND ${KINEDEX_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/web/test_web.py $<TARGET_FILE:kinedex> ${web_case}
                   ${KINEDEX_SCREENSHOT_DIR})
  # One browser at a time: two Chromiums beside each other on two cores starve the servers
  # they test. The cases check behaviour (what arrives, in order, within the limits), no
  # speed: that is bench/page_latency.py's and bench/serve_throughput.py's.
  set_tests_properties(Web.${web_case} PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "FAILED|Traceback"
                                                  RESOURCE_LOCK browser)
endforeach()

# kinedex show: its folder (core/offline/show_folder.hpp), its answers through the guard,
# its OSC control in and outputs (liblo), and a show killed mid-write and started again.
# GCC 12 with ASan's instrumentation warns falsely inside std::regex (-Wmaybe-uninitialized
# on std::function in _NFA): a warning there, not an error.
if(KINEDEX_SANITIZE STREQUAL "address" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(test_show.cpp PROPERTIES COMPILE_OPTIONS -Wno-error=maybe-uninitialized)
endif()
add_executable(kinedex_show_tests test_show_folder.cpp test_show.cpp test_show_takes.cpp)
target_link_libraries(kinedex_show_tests PRIVATE kinedex_test_support kinedex_cli kinedex_core kinedex_sim GTest::gtest_main PkgConfig::LIBLO)
add_dependencies(kinedex_show_tests kinedex)
gtest_discover_tests(kinedex_show_tests DISCOVERY_TIMEOUT 60)

# kinedex show's page in headless chromium, two tabs on one show (tests/web/test_show_page.py).
add_test(NAME Web.show COMMAND ${KINEDEX_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/web/test_show_page.py
                               $<TARGET_FILE:kinedex> ${KINEDEX_SCREENSHOT_DIR})
set_tests_properties(Web.show PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "FAILED|Traceback" RESOURCE_LOCK browser)

# A show's takes played as a skeleton and marked where each pattern would fire at its
# sensitivity, the marks against kinedex replay's fires (tests/web/test_show_takes.py).
add_test(NAME Web.show_takes COMMAND ${KINEDEX_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/web/test_show_takes.py
                                     $<TARGET_FILE:kinedex> ${KINEDEX_SCREENSHOT_DIR})
# Run alone: the marks' replay runs at the lowest priority, and beside the suite's builds
# (Package.*) it gets no CPU at all.
set_tests_properties(Web.show_takes PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "FAILED|Traceback"
                                               RESOURCE_LOCK browser RUN_SERIAL TRUE)

# A whole show from its page: takes, learn, an OSC and a MIDI cue, armed, a new performer,
# SIGKILL and restart (tests/web/test_whole_show.py).
add_test(NAME Web.whole_show COMMAND ${KINEDEX_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/web/test_whole_show.py
                                     $<TARGET_FILE:kinedex> $<TARGET_FILE:kinedex_cue_receivers>
                                     ${KINEDEX_SCREENSHOT_DIR})
set_tests_properties(Web.whole_show PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "FAILED|Traceback"
                                               SKIP_REGULAR_EXPRESSION "SKIPPED" RESOURCE_LOCK browser)

# The pages' tests run one at a time (the browser lock), so together they are the suite's
# longest chain. ctest starts the costliest first; where it has no timings of its own (CI's
# clean clone) the cost is this, and at their index they came last, one by one after every
# other test had ended (docs/design.md, "Build time, second pass").
set(web_tests endpoints library live flood learn performers first_performer hostile limits crossorigin
    show show_takes whole_show)
list(TRANSFORM web_tests PREPEND Web.)
set_tests_properties(${web_tests} PROPERTIES COST 100)
