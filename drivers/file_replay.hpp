// Replays a motion file into the pipeline, paced at the recording's rate times a factor,
// or as fast as the pipeline takes frames (speed 0: back-pressure, nothing lost). Owns the
// motion; run() is called on the pipeline's source thread, once per Pipeline::run.
#pragma once
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/stream/pipeline.hpp"

namespace kinedex::drivers {

class FileReplaySource final : public stream::Source {
public:
    // speed: 1 real time, 2 twice as fast, 0 as fast as possible.
    FileReplaySource(Motion motion, double speed, UpAxis up = UpAxis::automatic);
    stream::StreamSetup setup() override { return setup_; }
    void run(stream::FramePort& out, std::stop_token stop) override;
    bool live() const override { return false; }

private:
    Motion motion_;
    double speed_;
    stream::StreamSetup setup_;
};

}  // namespace kinedex::drivers
