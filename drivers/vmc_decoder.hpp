// The VMC protocol's performer-to-marionette messages, assembled into frames: a bone's
// local pose (/VMC/Ext/Bone/Pos), the avatar's root (/VMC/Ext/Root/Pos) and the sender's
// clock (/VMC/Ext/T), in Unity's axes as sent. A frame is one bundle; a sender of loose
// messages has its frame closed when a bone repeats, when Root/Pos follows bones, or when
// as many bones have come as in its last frame.
#pragma once
#include <array>
#include <cstdint>
#include <span>

#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/drivers/osc_reader.hpp"

namespace kinedex::drivers {

struct VmcFrame {
    std::array<UnityPose, kHumanoidBoneCount> bones;  // the last pose sent of each bone
    std::array<bool, kHumanoidBoneCount> present{};   // sent at least once in the stream
    UnityPose root;
    bool has_root = false;
    double sender_time = 0;  // /VMC/Ext/T of the frame, seconds
    bool has_time = false;
};

struct VmcCounters {
    std::int64_t packets = 0, frames = 0;
    std::int64_t malformed_packets = 0;  // not OSC
    std::int64_t wrong_arguments = 0;    // a VMC message with other argument types or counts
    std::int64_t bad_values = 0;         // not finite, huge, or a rotation that is not one
    std::int64_t unknown_bones = 0;      // not a HumanBodyBones name
    std::int64_t incomplete_frames = 0;  // a frame before every required bone had come
};

class VmcDecoder final : private OscVisitor {
public:
    class Listener {
    public:
        virtual ~Listener() = default;
        // A complete frame (every required bone sent at least once); valid for the call.
        virtual void frame(const VmcFrame& f) = 0;
    };
    explicit VmcDecoder(Listener& listener) : listener_(listener) {}
    // One datagram. false: not OSC (counted; byte offset of the fault in error_offset).
    bool feed(std::span<const std::uint8_t> packet, std::size_t& error_offset);
    const VmcCounters& counters() const { return counters_; }
    // Every required bone has been sent.
    bool has_required() const;

private:
    void bundle_begin() override { ++depth_; }
    void bundle_end() override;
    void message(OscMessage& m) override;
    void bone(OscMessage& m);
    bool read_pose(OscMessage& m, UnityPose& out);
    void close_frame();

    Listener& listener_;
    VmcFrame frame_;
    VmcCounters counters_;
    std::array<std::uint32_t, kHumanoidBoneCount> sent_in_{};  // frame number a bone was last sent in
    std::uint32_t frame_number_ = 1;
    int depth_ = 0;
    int bones_in_frame_ = 0, bones_in_last_frame_ = 0;
    bool pending_time_ = false;
};

}  // namespace kinedex::drivers
