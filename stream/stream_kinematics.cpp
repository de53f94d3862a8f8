#include "kinedex/stream/stream_kinematics.hpp"

#include <cassert>

namespace kinedex::stream {

StreamKinematics::StreamKinematics(const StreamSetup& s)
    : rotations_(s.encoding == FrameEncoding::local_rotations),
      frame_size_(rotations_ ? rotation_frame_size(s.skeleton) : s.skeleton.channel_count) {
    if (rotations_)
        rotation_fk_ = RotationFkPlan(s.skeleton, s.rig, s.z_up);
    else
        fk_ = FkPlan(s.skeleton, s.rig, s.z_up);
}

StreamKinematics::Context StreamKinematics::make_context() const {
    return rotations_ ? Context{{}, RotationFkPlan::Context(rotation_fk_)} : Context{FkPlan::Context(fk_), {}};
}

void StreamKinematics::run(const float* frame, std::span<Vec3> joints, Context& context) const {
    const std::span<const float> values(frame, static_cast<std::size_t>(frame_size_));
    if (rotations_)
        rotation_fk_.run(values, joints, context.rotations);
    else
        fk_.run(values, joints, context.channels);
}

void StreamKinematics::run_rows(std::span<const float* const> rows, std::span<Vec3* const> joints,
                                Context& context) const {
    assert(rows.size() == joints.size() && rows.size() <= static_cast<std::size_t>(kFkLanes));
    if (!rotations_) {
        fk_.run_frames(rows, joints, context.channels);
        return;
    }
    for (std::size_t i = 0; i < rows.size(); ++i)
        rotation_fk_.run({rows[i], static_cast<std::size_t>(frame_size_)}, {joints[i], kJointCount}, context.rotations);
}

}  // namespace kinedex::stream
