// Xsens MVN Analyze/Animate's network streamer (the "MVN real-time network streaming
// protocol", docs/devices.md, "Xsens MVN"): UDP datagrams of a 24-byte header ("MXTP" and a
// two-digit message type, sample counter, datagram counter whose top bit marks a pose's
// last datagram, item count, time code in ms, character id, segment counts, payload
// size; big-endian) and, for the pose as quaternions (type 02), 32 bytes per segment:
// id, position (x, y, z; metres) and rotation (re, i, j, k), in MVN's Z-up right-handed
// world. A pose may come in several datagrams: they are put together by sample counter.
// Several characters share a port; the decoder follows one (the first heard, or the one
// asked for) and says which.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "kinedex/core/runtime/fault.hpp"
#include "kinedex/drivers/frame_clock.hpp"

namespace kinedex::drivers {

inline constexpr int kMvnHeaderBytes = 24;
inline constexpr int kMvnSegmentBytes = 32;
inline constexpr int kMvnSegmentCount = 23;  // the body's segments: Pelvis (id 1) ... Left Toe (id 23)
inline constexpr int kMvnDefaultPort = 9763;

// MVN's segment ids less one, in the protocol's order (Table 1 of the specification).
enum class MvnSegment : int {
    pelvis,
    l5,
    l3,
    t12,
    t8,
    neck,
    head,
    right_shoulder,
    right_upper_arm,
    right_forearm,
    right_hand,
    left_shoulder,
    left_upper_arm,
    left_forearm,
    left_hand,
    right_upper_leg,
    right_lower_leg,
    right_foot,
    right_toe,
    left_upper_leg,
    left_lower_leg,
    left_foot,
    left_toe,
};
// The segment's name as MVN spells it ("Right Upper Arm"), by index (id - 1).
extern const std::array<const char*, kMvnSegmentCount> kMvnSegmentNames;

// One segment's pose: MVN's world (Z up, X forward, right-handed), metres; w, x, y, z.
struct MvnSegmentPose {
    std::array<float, 3> p{};
    std::array<float, 4> q{1, 0, 0, 0};
};

struct MvnPose {
    int character = 0;
    std::uint32_t sample = 0;   // the sample counter
    std::uint32_t time_ms = 0;  // the time code
    std::array<MvnSegmentPose, kMvnSegmentCount> segments;
};

struct XsensCounters {
    std::int64_t datagrams = 0;
    std::int64_t poses = 0;
    std::int64_t not_mxtp = 0;          // no "MXTP" and two digits at the start
    std::int64_t truncated = 0;         // shorter than its header or its items say
    std::int64_t wrong_sizes = 0;       // longer than its items, or a payload size that disagrees
    std::int64_t bad_values = 0;        // a segment id out of range, or a value not finite, huge or not a rotation
    std::int64_t incomplete_poses = 0;  // a pose whose datagrams did not all come
    std::int64_t late = 0;              // datagrams of a pose older than the last delivered (reordered)
    std::int64_t other_types = 0;       // meta data, scale, joint angles...: read past
    std::int64_t other_characters = 0;  // datagrams of characters not followed
    std::int64_t sender_restarts = 0;   // the sample counter or time code went back past the bound: a new run
};

// Limits on what a datagram may say (docs/devices.md, "Limits").
struct XsensLimits {
    static constexpr float kMaxPosition = 1e4f;  // metres from MVN's origin
    static constexpr float kUnitTolerance = 1e-2f;
    // Datagrams of one pose, as many as the decoder keeps track of: MVN sends one (760
    // bytes) for a body; 23 segments, 4 props and 40 finger segments at 32 bytes a segment in
    // datagrams near 1,500 bytes take 2.
    static constexpr int kMaxDatagramsPerPose = 32;
    // A step back of the sample counter by more than this many samples (over a second at
    // MVN's highest rate, 240 Hz), or of the time code by more than FrameClock::kMaxJumpS, is
    // the sender's run starting again (MVN restarted on the same address and port), not a
    // reordered datagram: the pose is taken and the stream goes on from it.
    static constexpr std::int32_t kMaxLateSamples = 240;
    static constexpr std::int32_t kMaxLateTimeMs = static_cast<std::int32_t>(FrameClock::kMaxJumpS * 1000);
};

class XsensDecoder : public XsensLimits {
public:
    class Listener {
    public:
        virtual ~Listener() = default;
        // A complete pose of the followed character (every body segment came).
        virtual void pose(const MvnPose& p) = 0;
        // A well-formed pose datagram of another character than the one followed (another
        // performer, docs/devices.md, "Several performers"). No allocation expected.
        virtual void other_character(int /*character*/) {}
    };
    // character: the one to follow; -1: the first heard.
    explicit XsensDecoder(Listener& listener, int character = -1)
        : listener_(listener), requested_character_(character), character_(character) {}
    // One datagram: a fault (counted) when it was refused, none when it was taken or read
    // past. No allocation.
    Fault feed(std::span<const std::uint8_t> datagram);
    // The character followed, -1 until one is heard (without one asked for).
    int character() const { return character_; }
    // A new sender: its counters, half-sent pose and (without one asked for) character are
    // not the last one's.
    void restart();
    const XsensCounters& counters() const { return counters_; }

private:
    Fault fault(std::int64_t& counter, std::size_t offset, const char* reason);
    void start_pose(std::uint32_t sample, std::uint32_t time_ms);
    // Whether a datagram at (sample, time_ms), older than a pose at (than_sample,
    // than_time_ms), is the sender's run starting again rather than a late datagram.
    static bool is_restart(std::uint32_t sample, std::uint32_t time_ms, std::uint32_t than_sample,
                           std::uint32_t than_time_ms);

    Listener& listener_;
    int requested_character_;  // the one asked for; -1: the first heard
    int character_;            // the one followed
    XsensCounters counters_;
    MvnPose pending_;
    bool have_pending_ = false;
    std::uint32_t have_segments_ = 0;   // bit s: segment s of the pending pose came
    std::uint32_t have_datagrams_ = 0;  // bit d: datagram d of the pending pose came
    int last_datagram_ = -1;            // the index of the pose's flagged last datagram, once it came
    bool delivered_any_ = false;
    std::uint32_t last_delivered_ = 0;
    std::uint32_t last_delivered_time_ms_ = 0;
};

}  // namespace kinedex::drivers
