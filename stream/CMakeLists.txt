# stream: the lock-free pipeline, its per-frame stages and sinks. Uses core.
kinedex_library(kinedex_stream stream pipeline.cpp frame_stage.cpp queue_port.cpp stream_kinematics.cpp wait.cpp motion_setup.cpp json_sink.cpp osc_sink.cpp
  recorder.cpp)
target_link_libraries(kinedex_stream PUBLIC kinedex_core Threads::Threads PRIVATE PkgConfig::LIBLO fmt::fmt)
kinedex_headers(stream)
