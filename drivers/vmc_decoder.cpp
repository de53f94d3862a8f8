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

// A name and seven numbers first (what follows is ignored: v2.1's Root/Pos adds six).
enum class PoseArguments { wrong, floats, numbers };
PoseArguments pose_arguments(std::string_view types) {
    if (types.size() < 8 || types[0] != 's') return PoseArguments::wrong;
    if (types.compare(1, 7, "fffffff") == 0) return PoseArguments::floats;  // what nearly every sender sends
    for (std::size_t i = 1; i < 8; ++i)
        if (types[i] != 'f' && types[i] != 'i' && types[i] != 'd' && types[i] != 'h') return PoseArguments::wrong;
    return PoseArguments::numbers;
}

// Seven numbers of other types (integers, doubles): rare, kept out of the floats' path.
[[gnu::noinline]] void read_numbers(OscMessage& m, UnityPose& pose) {
    for (float& v : pose.p) m.next_number(v);
    for (float& v : pose.q) m.next_number(v);
}

}  // namespace

Fault VmcDecoder::feed(std::span<const std::uint8_t> packet) {
    ++counters_.packets;
    depth_ = 0;
    clock_in_bundle_ = false;
    const Fault fault = read_osc_packet(packet, *this);
    if (fault) ++counters_.malformed_packets;
    return fault;
}

bool VmcDecoder::has_required() const {
    for (int b = 0; b < kHumanoidBoneCount; ++b)
        if (kHumanoidBones[b].required && !frame_.present[b]) return false;
    return true;
}

std::string VmcDecoder::missing_required() const {
    std::string out;
    if (!any_bone()) return out;
    for (int b = 0; b < kHumanoidBoneCount; ++b)
        if (kHumanoidBones[b].required && !frame_.present[b])
            out += (out.empty() ? "" : ", ") + std::string(kHumanoidBones[b].name);
    return out;
}

void VmcDecoder::restart() {
    bones_in_frame_ = bones_in_last_frame_ = 0;
    pending_time_ = false;
    clock_in_bundle_ = false;
    ++frame_number_;
}

void VmcDecoder::bundle_end() {
    if (--depth_ != 0) return;
    // A sender with a clock: its frame is complete when the bundle with the clock is.
    if (clock_in_bundle_ && bones_in_frame_ > 0) close_frame();
    clock_in_bundle_ = false;
}

bool VmcDecoder::read_pose(OscMessage& m, UnityPose& out, bool floats) {
    // Checked by pose_arguments: seven numbers follow; seven floats nearly always.
    UnityPose pose;
    if (floats) {
        for (float& v : pose.p) m.next_float(v);
        for (float& v : pose.q) m.next_float(v);
    } else {
        read_numbers(m, pose);
    }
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
        const PoseArguments arguments = pose_arguments(m.types());
        if (arguments == PoseArguments::wrong) {
            ++counters_.wrong_arguments;
            return;
        }
        if (depth_ == 0 && bones_in_frame_ > 0) close_frame();  // a loose sender's next frame
        std::string_view name;
        m.next_string(name);
        UnityPose root;
        if (!read_pose(m, root, arguments == PoseArguments::floats)) return;
        frame_.root = root;
        frame_.has_root = true;
    } else if (address == "/VMC/Ext/T") {
        float t = 0;
        if (!m.next_number(t)) {
            ++counters_.wrong_arguments;
            return;
        }
        if (!std::isfinite(t)) {
            ++counters_.bad_values;
            return;
        }
        if (depth_ == 0 && bones_in_frame_ > 0) close_frame();  // a loose sender's clock begins its next frame
        frame_.sender_time = t;
        pending_time_ = true;
        has_clock_ = true;
        clock_in_bundle_ = depth_ > 0;
    }
    // Other messages (/VMC/Ext/OK, blend shapes, trackers, cameras) are not poses.
}

void VmcDecoder::bone(OscMessage& m) {
    const PoseArguments arguments = pose_arguments(m.types());
    if (arguments == PoseArguments::wrong) {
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
    // A bone sent twice begins the next frame.
    if (sent_in_[*b] == frame_number_) close_frame();
    if (!read_pose(m, frame_.bones[*b], arguments == PoseArguments::floats)) return;
    frame_.present[*b] = true;
    if (sent_in_[*b] != frame_number_) ++bones_in_frame_;
    sent_in_[*b] = frame_number_;
    // As many bones as the last frame had closes this one without waiting: loose messages,
    // and bundles of a sender without a clock (whose bundles need not be frames).
    if (bones_in_frame_ == bones_in_last_frame_ && (depth_ == 0 || !has_clock_)) close_frame();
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
