# core: skeletons, formats, kinematics, features, segmentation, index, queries, patterns.
# No threads; no I/O but reading and writing files. Uses nothing of ours.
add_library(kinedex_core
  error.cpp text.cpp file_text.cpp skeleton.cpp asf_reader.cpp amc_reader.cpp asf_writer.cpp bvh_reader.cpp bvh_writer.cpp
  atomic_file.cpp rig_map.cpp kinematics.cpp rotation_fk.cpp features.cpp template_features.cpp segmentation.cpp motion_file.cpp index.cpp query.cpp index_file.cpp index_frames.cpp pattern.cpp pattern_bank.cpp
  segment_pattern.cpp segment_pattern_json.cpp segment_pattern_bank.cpp)
target_include_directories(kinedex_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(ZLIB REQUIRED)
target_link_libraries(kinedex_core PUBLIC Eigen3::Eigen fmt::fmt PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json)
