// Forward kinematics for the stream's frame encoding (channel values or device
// quaternions): one immutable plan, agreed at set-up and shared by the source's thread
// and the per-frame thread, each running it with a Context of its own.
#pragma once
#include <span>

#include "kinedex/core/runtime/kinematics.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"
#include "kinedex/stream/frame.hpp"

namespace kinedex::stream {

class StreamKinematics {
public:
    // Scratch for one thread's runs.
    struct Context {
        FkPlan::Context channels;
        RotationFkPlan::Context rotations;
    };

    explicit StreamKinematics(const StreamSetup& s);
    Context make_context() const;
    // Values a frame holds in the stream's encoding.
    int frame_size() const { return frame_size_; }
    // One frame's joints.
    void run(const float* frame, std::span<Vec3> joints, Context& context) const;
    // Up to kFkLanes frames anywhere, rows[l] to joints[l] (vector lanes for channel frames).
    void run_rows(std::span<const float* const> rows, std::span<Vec3* const> joints, Context& context) const;

private:
    bool rotations_;
    int frame_size_;
    FkPlan fk_;
    RotationFkPlan rotation_fk_;
};

}  // namespace kinedex::stream
