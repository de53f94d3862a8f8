# core: two rooms, each a target, linking downwards only (tests/layering/check_layering.cmake
# checks the includes against the same rule, cmake/kinedex_link_rules.cmake the links).
#   runtime/  what the per-frame path runs: plans, trackers, matchers (no I/O, no JSON,
#             no allocation after set-up). Uses nothing of ours.
#   offline/  formats, rig mapping, whole-motion passes, the index and its file, queries,
#             learning, pattern files. Uses runtime.
add_subdirectory(runtime)
add_subdirectory(offline)

# Both rooms, for the folders above core.
kinedex_library(kinedex_core core)
target_link_libraries(kinedex_core INTERFACE kinedex_core_offline kinedex_core_runtime)
kinedex_headers(core)
