// OptiTrack Motive's NatNet stream (docs/devices.md, "OptiTrack Motive (NatNet)"): UDP
// packets of a 4-byte header (message id, payload size; little-endian) and a payload whose
// layout depends on the NatNet version the server announced in its NAT_SERVERINFO. The
// model descriptions (NAT_MODELDEF, asked for on the command port) give each skeleton's
// bones: name, id, parent id and offset from the parent (metres). A frame of data
// (NAT_FRAMEOFDATA) carries marker sets, rigid bodies, skeletons (each bone a rigid body
// whose id is skeleton id << 16 | bone id), assets (4.1+), labeled markers, force plates,
// devices, then the frame's time stamp; from NatNet 4.1 each of those sections starts with
// its size in bytes. Positions are in metres, rotations quaternions x, y, z, w, in Motive's
// right-handed Y-up world (unless its "Up Axis" says Z). NatNet 3.0 to 4.x.
//
// Pure functions over bytes: every refusal is a Fault naming the byte offset of what was
// wrong and what it was.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinedex/core/runtime/fault.hpp"
#include "kinedex/drivers/frame_clock.hpp"

namespace kinedex::drivers {

inline constexpr int kNatNetCommandPort = 1510;
inline constexpr int kNatNetDataPort = 1511;
inline constexpr const char* kNatNetMulticastGroup = "239.255.42.99";
inline constexpr std::size_t kNatNetHeaderBytes = 4;
// The server's name field of NAT_SERVERINFO and NAT_CONNECT (sSender.szName).
inline constexpr std::size_t kNatNetNameBytes = 256;
// A bone of a frame's skeleton: id, position, rotation, mean error, tracking flags.
inline constexpr std::size_t kNatNetRigidBodyBytes = 4 + 12 + 16 + 4 + 2;
// Bones of one skeleton, as many as the SDK has room for (MAX_SKELRIGIDBODIES).
inline constexpr int kNatNetMaxBones = 200;
// The highest bone id of a skeleton first described once the stream runs (Motive numbers a
// skeleton's bones from 1): its follower's id table is made this big at the opening.
inline constexpr int kNatNetMaxLateBoneId = 1023;

// Message ids (NatNetTypes.h).
enum class NatNetMessage : std::uint16_t {
    connect = 0,
    server_info = 1,
    request = 2,
    response = 3,
    request_model_def = 4,
    model_def = 5,
    request_frame_of_data = 6,
    frame_of_data = 7,
    message_string = 8,
    disconnect = 9,
    keep_alive = 10,
    unrecognized_request = 100,
};

struct NatNetVersion {
    int major = 0, minor = 0;
    bool at_least(int ma, int mi) const { return major > ma || (major == ma && minor >= mi); }
};

struct NatNetServerInfo {
    std::string application;  // "Motive"
    std::array<int, 4> application_version{};
    NatNetVersion natnet;
};

struct NatNetBoneDescription {
    std::string name;               // as Motive names it: "Hip", or "Skeleton_Hip" with the asset's name
    int id = 0;                     // 1 for the first bone
    int parent = 0;                 // the parent bone's id; 0 (or -1): none, the skeleton's root
    std::array<float, 3> offset{};  // from the parent, metres, the parent's axes at rest
};
struct NatNetSkeletonDescription {
    std::string name;
    int id = 0;
    std::vector<NatNetBoneDescription> bones;
};
struct NatNetModel {
    std::vector<NatNetSkeletonDescription> skeletons;
    int marker_sets = 0, rigid_bodies = 0, others = 0;  // descriptions read past
};
// A skeleton's description as it lies in a NAT_MODELDEF packet: its names are views of the
// packet (no allocation), valid while the packet is.
struct NatNetBoneView {
    std::string_view name;
    int id = 0, parent = 0;
    std::array<float, 3> offset{};
};
struct NatNetSkeletonView {
    std::string_view name;
    int id = 0;
    int bone_count = 0;
    std::array<NatNetBoneView, kNatNetMaxBones> bones;
};
// A skeleton read in place, as a description that owns its names (set-up: allocates).
NatNetSkeletonDescription owned_description(const NatNetSkeletonView& s);
// Whoever reads the skeletons of a NAT_MODELDEF as they are read (read_natnet_model).
class NatNetModelReader {
public:
    virtual ~NatNetModelReader() = default;
    virtual void skeleton(const NatNetSkeletonView& s) = 0;
};

// Limits on what a packet may say (docs/devices.md, "Limits").
struct NatNetLimits {
    static constexpr float kMaxPosition = 1e4f;  // metres from Motive's origin
    static constexpr float kUnitTolerance = 1e-2f;
    static constexpr std::int32_t kMaxCount = 100000;  // items of a section (markers, bodies, channels...)
    static constexpr int kMaxSkeletons = 100;          // MAX_SKELETONS
    // A step back of the frame number by more than this (over a second at Motive's
    // highest rate), or of the time stamp by more than FrameClock::kMaxJumpS, is Motive's
    // run starting again (a new take, the timeline rewound), not a reordered packet.
    static constexpr std::int32_t kMaxLateFrames = 1000;
};

// The packet's header: its message id and payload size, checked against the datagram's
// size. A fault when the datagram is shorter or longer than it says.
Fault natnet_header(std::span<const std::uint8_t> packet, NatNetMessage& id);
// NAT_SERVERINFO: the server's name and versions. A fault when malformed.
Fault parse_natnet_server_info(std::span<const std::uint8_t> packet, NatNetServerInfo& out);
// NAT_MODELDEF in the stream's version: the skeletons (marker sets, rigid bodies, force
// plates, devices, cameras and assets read past). A fault when malformed. Allocates (the
// opening reads it, never the per-frame path).
Fault parse_natnet_model(std::span<const std::uint8_t> packet, NatNetVersion version, NatNetModel& out);
// The same packet read without allocating (a skeleton described once the stream runs):
// each skeleton handed to `reader` in `scratch` as it is read, before the packet is known
// whole; a fault when malformed (the skeletons handed on before it were read whole).
Fault read_natnet_model(std::span<const std::uint8_t> packet, NatNetVersion version, NatNetSkeletonView& scratch,
                        NatNetModelReader& reader);

// One bone's pose in a frame, as sent (local to its parent or global: Motive's setting).
struct NatNetBonePose {
    std::array<float, 3> p{};            // metres
    std::array<float, 4> q{0, 0, 0, 1};  // x, y, z, w
};
// The followed skeleton's bones in one frame, in the description's order.
struct NatNetFrame {
    std::int32_t frame_number = 0;
    double timestamp = 0;  // seconds, Motive's clock
    int bone_count = 0;
    std::array<NatNetBonePose, kNatNetMaxBones> bones;
};

struct NatNetCounters {
    std::int64_t packets = 0;
    std::int64_t frames = 0;
    std::int64_t truncated = 0;       // shorter than its header or a count says
    std::int64_t wrong_sizes = 0;     // longer than its header says, or a section's byte count disagrees
    std::int64_t bad_values = 0;      // a count out of range, a value not finite, huge or not a rotation
    std::int64_t other_messages = 0;  // server info, model definitions, responses...: not frames
    std::int64_t no_skeleton = 0;     // frames without the followed skeleton (not tracked, not streamed)
    std::int64_t wrong_model = 0;     // the skeleton's bones are not the description's (models changed)
    std::int64_t late = 0;            // frames older than the last delivered (reordered, repeated)
    std::int64_t sender_restarts = 0;
    std::int64_t models_changed = 0;  // frames flagged "tracked models changed" (frame parameters 0x02)
};

class NatNetFrameDecoder : public NatNetLimits {
public:
    class Listener {
    public:
        virtual ~Listener() = default;
        virtual void frame(const NatNetFrame& f) = 0;
        // A frame (read whole, without a fault) carries skeleton `id` besides the followed
        // one; called for each such skeleton, after frame() (no allocation).
        virtual void other_skeleton(std::int32_t /*id*/) {}
        // A frame says Motive's tracked models changed (a skeleton added, removed, renamed):
        // the SDK's clients ask for the descriptions again (no allocation).
        virtual void models_changed() {}
    };
    // Follows `skeleton` in frames of `version` (set-up: allocates the bone id table, with
    // room for bone ids up to `id_room` - 1 at least, for follow()).
    NatNetFrameDecoder(Listener& listener, NatNetVersion version, const NatNetSkeletonDescription& skeleton,
                       std::size_t id_room = 0);
    // Follows another skeleton from now on (a late one), without allocating: false, and
    // nothing changed, when a bone id does not fit the room made at set-up or the bones are
    // more than kNatNetMaxBones.
    bool follow(int skeleton_id, std::span<const NatNetBoneDescription> bones);
    // One packet: a fault (counted) when it was refused, none when it was taken or read
    // past. No allocation.
    Fault feed(std::span<const std::uint8_t> packet);
    // A new sender: the last frame's number is not this one's.
    void restart() { delivered_any_ = false; }
    const NatNetCounters& counters() const { return counters_; }
    NatNetVersion version() const { return version_; }

private:
    // Counts the fault and returns it.
    Fault fault(std::int64_t& counter, const Fault& f);
    bool is_late(std::int32_t frame_number, double timestamp);

    Listener& listener_;
    NatNetVersion version_;
    int skeleton_id_ = 0;
    int bone_count_ = 0;
    std::vector<std::int16_t> slot_of_bone_;  // bone id -> index in the description; -1: none
    NatNetCounters counters_;
    NatNetFrame frame_;
    bool delivered_any_ = false;
    std::int32_t last_frame_ = 0;
    double last_timestamp_ = 0;
};

}  // namespace kinedex::drivers
