// What a source delivers, kept as a BVH-style motion: the stream's skeleton and rate,
// channel values per frame (a rotation frame's quaternions as the skeleton's Z-X-Y Euler
// channels). A frame number the source skipped repeats the frame before, so the motion
// keeps the stream's rate. A FramePort, so any source records without a pipeline. Owns the
// frames it keeps; pushes come from the source's thread, and the motion is read after the
// source's run() has returned.
#pragma once
#include <atomic>
#include <cstdint>
#include <vector>

#include "kinedex/core/runtime/skeleton.hpp"
#include "kinedex/stream/source.hpp"

namespace kinedex::stream {

class Recorder final : public FramePort {
public:
    // Throws Error for a skeleton that is not BVH-style (ASF bone ends).
    explicit Recorder(const StreamSetup& setup);
    // The source's thread only. Grows its buffer (amortized): a recording is not the
    // real-time path.
    bool try_push(SkeletonFrame& frame) override { return push_wait(frame); }
    bool push_wait(SkeletonFrame& frame) override;
    // Frames recorded so far (any thread).
    std::int64_t frames() const { return frames_.load(std::memory_order_acquire); }
    // The recording up to now (after the source has stopped).
    Motion motion(const std::string& path) const;

private:
    StreamSetup setup_;
    ChannelBuffer channels_;
    std::vector<float> row_;
    std::atomic<std::int64_t> frames_{0};
    std::int64_t first_index_ = -1;
};

}  // namespace kinedex::stream
