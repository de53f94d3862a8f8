#include "kinedex/drivers/vmc_decoder.hpp"

#include <cmath>

namespace kinedex::drivers {
namespace {

constexpr float kMaxCoordinate = 1e4f;  // metres: anything larger is not a body

bool plausible(const UnityPose& pose) {
    for (float v : pose.p)
        if (!(std::fabs(v) <= kMaxCoordinate)) return false;  // also NaN
    float n2 = 0;
    for (float v : pose.q) {
        if (!std::isfinite(v)) return false;
        n2 += v * v;
    }
    return n2 >= 0.25f && n2 <= 4.0f;
}

}  // namespace

bool VmcDecoder::feed(std::span<const std::uint8_t> packet, std::size_t& error_offset) {
    ++counters_.packets;
    depth_ = 0;
    if (!read_osc_packet(packet, *this, error_offset)) {
        ++counters_.malformed_packets;
        return false;
    }
    return true;
}

bool VmcDecoder::has_required() const {
    for (int b = 0; b < kHumanoidBoneCount; ++b)
        if (kHumanoidBones[b].required && !frame_.present[b]) return false;
    return true;
}

void VmcDecoder::restart() {
    bones_in_frame_ = bones_in_last_frame_ = 0;
    pending_time_ = false;
    ++frame_number_;
}

void VmcDecoder::bundle_end() {
    // A frame is the outermost bundle that carried bones.
    if (--depth_ == 0 && bones_in_frame_ > 0) close_frame();
}

bool VmcDecoder::read_pose(OscMessage& m, UnityPose& out) {
    UnityPose pose;
    for (float& v : pose.p) m.next_float(v);
    for (float& v : pose.q) m.next_float(v);
    if (!plausible(pose)) {
        ++counters_.bad_values;
        return false;
    }
    const float n =
        std::sqrt(pose.q[0] * pose.q[0] + pose.q[1] * pose.q[1] + pose.q[2] * pose.q[2] + pose.q[3] * pose.q[3]);
    for (float& v : pose.q) v /= n;
    out = pose;
    return true;
}

void VmcDecoder::message(OscMessage& m) {
    const std::string_view address = m.address();
    if (address == "/VMC/Ext/Bone/Pos") {
        bone(m);
    } else if (address == "/VMC/Ext/Root/Pos") {
        // (s "root", 7 floats) or, since v2.1, 6 more (MR scale and offset, not needed).
        if (m.types() != "sfffffff" && m.types() != "sfffffffffffff") {
            ++counters_.wrong_arguments;
            return;
        }
        if (depth_ == 0 && bones_in_frame_ > 0) close_frame();  // a loose sender's next frame
        std::string_view name;
        m.next_string(name);
        UnityPose root;
        if (!read_pose(m, root)) return;
        frame_.root = root;
        frame_.has_root = true;
    } else if (address == "/VMC/Ext/T") {
        float t = 0;
        if (m.types() != "f" || !m.next_float(t) || !std::isfinite(t)) {
            ++counters_.wrong_arguments;
            return;
        }
        frame_.sender_time = t;
        pending_time_ = true;
    }
    // Other messages (/VMC/Ext/OK, blend shapes, trackers, cameras) are not poses.
}

void VmcDecoder::bone(OscMessage& m) {
    if (m.types() != "sfffffff") {
        ++counters_.wrong_arguments;
        return;
    }
    std::string_view name;
    m.next_string(name);
    const std::optional<int> b = humanoid_bone_of(name);
    if (!b) {
        ++counters_.unknown_bones;
        return;
    }
    if (*b < 0) return;  // a humanoid bone the joints do not need (fingers, eyes)
    // Loose messages: a bone sent twice begins the next frame.
    if (depth_ == 0 && sent_in_[*b] == frame_number_) close_frame();
    if (!read_pose(m, frame_.bones[*b])) return;
    frame_.present[*b] = true;
    if (sent_in_[*b] != frame_number_) ++bones_in_frame_;
    sent_in_[*b] = frame_number_;
    // Loose messages: as many bones as the last frame had closes this one without waiting.
    if (depth_ == 0 && bones_in_frame_ == bones_in_last_frame_) close_frame();
}

void VmcDecoder::close_frame() {
    if (bones_in_frame_ == 0) return;
    frame_.has_time = pending_time_;
    if (has_required()) {
        ++counters_.frames;
        listener_.frame(frame_);
    } else {
        ++counters_.incomplete_frames;
    }
    pending_time_ = false;
    bones_in_last_frame_ = bones_in_frame_;
    bones_in_frame_ = 0;
    ++frame_number_;
}

}  // namespace kinedex::drivers
