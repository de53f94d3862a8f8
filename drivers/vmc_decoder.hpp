// The VMC protocol's performer-to-marionette messages, assembled into frames: a bone's
// local pose (/VMC/Ext/Bone/Pos), the avatar's root (/VMC/Ext/Root/Pos) and the sender's
// clock (/VMC/Ext/T), in Unity's axes as sent. Senders lay a frame out differently:
// SlimeVR and kinedex send one bundle (the clock first); Virtual Motion Capture tears it
// (bundles of 13 bones, then a root bundle with the rest nested in it and the clock last);
// others send loose messages. So a frame ends
// - for a sender with a clock, at the end of the outermost bundle that carried it;
// - when a bone repeats (any sender);
// - for a sender without a clock, or loose messages, when as many bones have come as in
//   its last frame; for loose messages also when Root/Pos or the clock follows bones.
// Numbers are read whatever their numeric type (f, i, d, h), and arguments past those a
// message needs are ignored, as the protocol says.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>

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
    std::int64_t wrong_arguments = 0;  // a VMC message without the arguments it needs (too few, a string for a number)
    std::int64_t bad_values = 0;       // not finite, huge, or a rotation that is not one
    std::int64_t unknown_bones = 0;    // not a HumanBodyBones name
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
    // One datagram. A fault when it is not OSC (counted); none when it was read, even if
    // some of its messages were counted and skipped (wrong arguments, bad values).
    Fault feed(std::span<const std::uint8_t> packet);
    const VmcCounters& counters() const { return counters_; }
    // Every required bone has been sent.
    bool has_required() const;
    // The required bones never sent, by name ("Head, LeftHand"); empty when none is missing
    // or no bone came at all. Allocates: for reports.
    std::string missing_required() const;
    // Whether any bone has come.
    bool any_bone() const {
        for (bool p : frame_.present)
            if (p) return true;
        return false;
    }
    // Drops the frame being assembled (a new sender's bones must not complete it); the
    // bones sent so far stay known.
    void restart();

private:
    void bundle_begin() override { ++depth_; }
    void bundle_end() override;
    void message(OscMessage& m) override;
    void bone(OscMessage& m);
    bool read_pose(OscMessage& m, UnityPose& out, bool floats);
    void close_frame();

    Listener& listener_;
    VmcFrame frame_;
    VmcCounters counters_;
    std::array<std::uint32_t, kHumanoidBoneCount> sent_in_{};  // frame number a bone was last sent in
    std::uint32_t frame_number_ = 1;
    int depth_ = 0;
    int bones_in_frame_ = 0, bones_in_last_frame_ = 0;
    bool pending_time_ = false;
    bool has_clock_ = false;        // a /VMC/Ext/T has come in the stream
    bool clock_in_bundle_ = false;  // ... in the outermost bundle being read
};

}  // namespace kinedex::drivers
