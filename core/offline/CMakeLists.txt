# core/offline: formats, rig mapping, whole-motion passes, index, queries, learning,
# pattern files. Uses core/runtime.
kinedex_library(kinedex_core_offline core_offline
  error.cpp text.cpp file_text.cpp atomic_file.cpp
  asf_reader.cpp amc_reader.cpp asf_writer.cpp bvh_reader.cpp bvh_writer.cpp motion_file.cpp motion_setup.cpp rig_map.cpp
  poses.cpp poses_bvh.cpp labels.cpp joint_map.cpp show_folder.cpp pattern_sensitivity.cpp take_playback.cpp wire_name.cpp
  dtw_classifier.cpp dtw_poses.cpp
  clip_features.cpp library_search.cpp library_read.cpp length_unit.cpp
  segmentation.cpp index.cpp query.cpp index_file.cpp index_frames.cpp
  pattern_search.cpp keyframe_search.cpp pattern_learning.cpp pattern_json.cpp json_fields.cpp mirror.cpp
  segment_pattern_search.cpp segment_pattern_learning.cpp segment_pattern_json.cpp
  pattern_choice.cpp column_choice.cpp threshold_gap.cpp threshold_cuts.cpp two_performer_choice.cpp examples_alone_choice.cpp motion_features.cpp pattern_kind_choice.cpp eval_clips.cpp eval_peer.cpp eval.cpp job_pool.cpp template_cache.cpp)
target_link_libraries(kinedex_core_offline PUBLIC kinedex_core_runtime Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB Threads::Threads)
