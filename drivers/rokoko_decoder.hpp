// Rokoko Studio's live stream, JSON v3 (docs/devices.md, "Rokoko Studio Live"): one UTF-8
// JSON object a UDP datagram, {"version": 3, "fps": F, "scene": {"timestamp": S, "actors":
// [{"name": N, "body": {"hip": {"position": {x, y, z}, "rotation": {x, y, z, w}}, ...}},
// ...], "props": [...]}}. Each joint's pose is in Studio's world: Unity's axes (left-handed,
// Y up), metres, the rotation the joint's world rotation, which is Studio's reference
// T-pose rotation (kRokokoTPose) when the actor stands in T-pose. Several actors share a
// datagram; the decoder follows one (the one asked for by name, or the first heard) and
// says which, and may follow others for other performers, every actor read from one parse
// of the datagram. A fast reader of its own reads the common case (JSON of Studio's layout
// without a fault; drivers/detail/rokoko_fast_reader.hpp); every other datagram is read with
// simdjson's On-Demand API straight into fixed poses (every value visited in order, so what
// is read past is checked to be JSON too), which names the fault; the datagram is copied
// into a padded buffer of the decoder's and parsed by a parser of its own, both allocated
// when the decoder is made: nothing is allocated per datagram. A datagram's size and
// nesting are bounded. LZ4-compressed JSON (Studio's "Unity" and "Unreal" presets) is
// recognised and refused with its own counter.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "kinedex/core/runtime/fault.hpp"
#include "kinedex/core/runtime/humanoid_rig.hpp"

namespace kinedex::drivers {

inline constexpr int kRokokoDefaultPort = 14043;

// The body joints of Studio's JSON the humanoid bones are read from, by HumanoidBone
// ("hip" is Hips, "chest" UpperChest, "leftUpLeg" LeftUpperLeg ...; no joint is Chest).
// nullptr: a bone Studio has no joint for.
extern const std::array<const char*, kHumanoidBoneCount> kRokokoJointOfBone;
// Studio's reference T-pose: each bone's world rotation (Unity's axes; x, y, z, w) when the
// actor stands in T-pose (Rokoko's Unity plugin, Actor.cs, SmartsuitTPose; the Blender
// plugin's animation_lists.py has the same in w, x, y, z).
extern const std::array<std::array<float, 4>, kHumanoidBoneCount> kRokokoTPose;

struct RokokoJointPose {
    std::array<float, 3> p{};            // metres, Studio's world (Unity's axes)
    std::array<float, 4> q{0, 0, 0, 1};  // x, y, z, w
};

struct RokokoPose {
    static constexpr int kMaxNameBytes = 63;
    std::array<char, kMaxNameBytes + 1> name{};  // the actor's, NUL-terminated
    double timestamp = 0;                        // scene.timestamp, seconds
    double fps = 0;                              // the datagram's "fps"; 0: none sent
    std::uint32_t packet = 0;                    // datagrams decoded before this one (a counter)
    std::array<RokokoJointPose, kHumanoidBoneCount> bones;
    std::array<bool, kHumanoidBoneCount> present{};
};

struct RokokoCounters {
    std::int64_t datagrams = 0;
    std::int64_t frames = 0;
    std::int64_t oversized = 0;       // larger than kMaxDatagramBytes
    std::int64_t compressed = 0;      // an LZ4 frame (Studio set to LZ4, not JSON)
    std::int64_t not_json = 0;        // not JSON, or JSON not of Studio's layout
    std::int64_t truncated = 0;       // JSON that ends before its document does
    std::int64_t too_deep = 0;        // nested deeper than kMaxDepth
    std::int64_t wrong_version = 0;   // "version" not 3 or 4
    std::int64_t missing_fields = 0;  // no scene.actors, or a joint without all of x, y, z (w)
    std::int64_t missing_joints = 0;  // the followed actor lacks a joint the standard joints need
    std::int64_t bad_values = 0;      // a value not a number, not finite, huge, or not a rotation
    std::int64_t without_actor = 0;   // datagrams without the followed actor
    std::int64_t other_actors = 0;    // actors not followed, over all datagrams
};

// Limits on what a datagram may say (docs/devices.md, "Limits").
struct RokokoLimits {
    // One datagram, as UDP carries it (IPv4's largest payload is 65,507 bytes); five actors
    // with fingers and faces, Studio's most, take about 50 KB.
    static constexpr std::size_t kMaxDatagramBytes = 65536;
    // Objects and arrays within each other: Studio's layout needs 6.
    static constexpr int kMaxDepth = 16;
    static constexpr float kMaxPosition = 1e4f;  // metres from Studio's origin
    static constexpr float kUnitTolerance = 1e-2f;
};

struct RokokoFastRead;  // drivers/detail/rokoko_fast_reader.hpp

class RokokoDecoder : public RokokoLimits {
public:
    class Listener {
    public:
        virtual ~Listener() = default;
        // A datagram's pose of the followed actor (every joint the standard joints need came).
        virtual void pose(const RokokoPose& p) = 0;
        // Another actor than the one followed, read whole and without a fault so far (another
        // performer, docs/devices.md, "Several performers"), while the datagram is read.
        virtual void other_actor(const char* /*name*/) {}
    };
    // The most actors followed besides the first (also_follow).
    static constexpr int kMaxAlsoFollowed = 8;

    // actor: the name of the one to follow; empty: the first heard. Longer names than
    // RokokoPose::kMaxNameBytes are never followed. Allocates the parser, its buffer and the
    // fast reader's actors (RokokoFastRead).
    explicit RokokoDecoder(Listener& listener, std::string_view actor = {});
    ~RokokoDecoder();
    RokokoDecoder(const RokokoDecoder&) = delete;
    RokokoDecoder& operator=(const RokokoDecoder&) = delete;

    // One datagram: a fault (counted) when it was refused, with the byte offset, the field
    // ("scene.actors", "version", a joint's name ...) and its part ("position.x" ... or "");
    // none when it was taken or read past. Parsed once: the followed actor's pose goes to the
    // listener, then each actor also followed to its own (in the order they were added), as
    // a decoder of its own following it would deliver it. No allocation.
    Fault feed(std::span<const std::uint8_t> datagram);
    // Also follows `actor` (1 to RokokoPose::kMaxNameBytes bytes) from the next datagram on
    // (or from the actor being read, when called from other_actor), its poses going to
    // `listener`; its faults refuse its pose only and are not counted. false when
    // kMaxAlsoFollowed are followed already. No allocation.
    bool also_follow(Listener& listener, std::string_view actor);
    // The actor followed; empty until one is heard (without one asked for).
    const char* actor() const { return followed_.data(); }
    // A new sender: without one asked for, the next actor heard is followed.
    void restart();
    // true: every datagram read by the general reader (simdjson's) alone, not first by the
    // fast one (drivers/detail/rokoko_fast_reader.hpp), for the tests and benchmarks comparing the
    // two; false (as made): the fast reader first. Allocates when turned back on.
    void read_generally_only(bool general);
    const RokokoCounters& counters() const { return counters_; }

    class Reader;  // the walk over simdjson's document (rokoko_decoder.cpp)
    struct Json;   // simdjson's parser and the padded buffer (rokoko_decoder.cpp)

private:
    // An actor followed besides the first, and what the datagram being read had of it.
    struct AlsoFollowed {
        Listener* listener = nullptr;
        std::array<char, RokokoPose::kMaxNameBytes + 1> name{};
        bool found = false;
        bool faulty = false;  // a fault in its joints in this datagram
        RokokoPose pose;
    };

    // The poses to the listeners, and the fault, after a datagram was read (whole or not).
    Fault deliver(Reader& reader, bool whole);

    Listener& listener_;
    std::unique_ptr<Json> json_;
    std::unique_ptr<RokokoFastRead> fast_;  // null: the general reader only
    std::array<char, RokokoPose::kMaxNameBytes + 1> requested_{};
    std::array<char, RokokoPose::kMaxNameBytes + 1> followed_{};
    RokokoCounters counters_;
    RokokoPose chosen_;   // the followed actor's pose in the datagram being read
    RokokoPose current_;  // the actor being read
    std::array<AlsoFollowed, kMaxAlsoFollowed> also_{};
    int also_count_ = 0;
};

}  // namespace kinedex::drivers
