// Any motion file played as OptiTrack Motive streams a skeleton over NatNet: the 21 bones of
// Motive's baseline skeleton (Hip, Ab, Chest, Neck, Head, LShoulder, LUArm, LFArm, LHand, the
// right arm, LThigh, LShin, LFoot, the right leg, LToe, RToe; ids 1 to 21, named with the
// asset's name as a prefix, "Skeleton_Hip", as Motive's naming convention streams them),
// metres, Motive's right-handed Y-up world, each bone local to its parent ("Local Rigid
// Bodies") or global. A server as Motive is one: it answers NAT_CONNECT with NAT_SERVERINFO
// and NAT_REQUEST_MODELDEF with NAT_MODELDEF on its command port, and sends each frame
// (NAT_FRAMEOFDATA) to every client that connected (unicast) until it falls silent; NatNet
// 3.0, 3.1, 4.0 or 4.1 layouts. Faults injected on purpose (drops, reordering, truncation).
// An encoder of its own, independent of drivers/natnet_decoder.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <stop_token>
#include <string>
#include <vector>

#include "kinedex/sim/network_send.hpp"
#include "kinedex/sim/vmc_performer.hpp"

namespace kinedex::sim {

inline constexpr int kMotiveBones = 21;

struct MotiveFramePose {
    std::array<std::array<float, 3>, kMotiveBones> p{};  // metres
    std::array<std::array<float, 4>, kMotiveBones> q{};  // x, y, z, w
};

class NatNetPerformer {
public:
    // local: bones relative to their parents (Motive's "Local Rigid Bodies"); else global.
    NatNetPerformer(const VmcPerformer& performer, bool local);
    int frames() const { return static_cast<int>(frames_.size()); }
    double fps() const { return fps_; }
    const MotiveFramePose& frame(int i) const { return frames_[static_cast<std::size_t>(i)]; }
    // Each bone's offset from its parent at rest (the model description's), metres.
    const std::array<std::array<float, 3>, kMotiveBones>& offsets() const { return offsets_; }

private:
    std::vector<MotiveFramePose> frames_;
    std::array<std::array<float, 3>, kMotiveBones> offsets_{};
    double fps_;
};

// The bone names without the asset's prefix ("Hip"), by id - 1, and their parents' ids.
extern const std::array<const char*, kMotiveBones> kMotiveBoneNames;
extern const std::array<int, kMotiveBones> kMotiveBoneParents;

struct NatNetStreamLayout {
    int major = 4, minor = 1;           // the NatNet version of the packets
    std::string skeleton = "Skeleton";  // the asset's name
    int skeleton_id = 1;
    bool prefix_names = true;  // "Skeleton_Hip" rather than "Hip"
};

// The packets, whole with their 4-byte header.
// multicast: the group the frames go to (the server info says so), empty for unicast.
std::vector<std::uint8_t> natnet_server_info_packet(const NatNetStreamLayout& layout, const std::string& multicast = {},
                                                    int data_port = 1511);
// One marker set and the skeleton (descriptions of `extra_skeletons` more after it, named
// "<skeleton>2"..., with ids skeleton_id + 1...).
std::vector<std::uint8_t> natnet_model_packet(const NatNetPerformer& performer, const NatNetStreamLayout& layout,
                                              int extra_skeletons = 0);
// Several performers, each a skeleton of its own body ("<skeleton>", "<skeleton>2"...).
std::vector<std::uint8_t> natnet_model_packet(std::span<const NatNetPerformer* const> performers,
                                              const NatNetStreamLayout& layout);
// Frame `number` at `timestamp` seconds: an empty marker set section, a rigid body, the
// skeleton (and `extra_skeletons` copies), labeled markers, the suffix.
std::vector<std::uint8_t> natnet_frame_packet(const MotiveFramePose& pose, std::int32_t number, double timestamp,
                                              const NatNetStreamLayout& layout, int extra_skeletons = 0);
// Several performers' poses, skeleton k the k-th pose; `params` the frame parameters
// (0x01 recording, 0x02 tracked models changed).
std::vector<std::uint8_t> natnet_frame_packet(std::span<const MotiveFramePose* const> poses, std::int32_t number,
                                              double timestamp, const NatNetStreamLayout& layout,
                                              std::uint16_t params = 0);

struct NatNetSendOptions : NetworkSendOptions {
    double wait_s = 0;  // for the first client; 0: until a stop
    NatNetStreamLayout layout;
    int extra_skeletons = 0;  // more performers (copies of the first, "<skeleton>2"...)
    // Frames to this multicast group's data_port (Motive's Multicast transmission type),
    // not to each client; empty: unicast.
    std::string multicast;
    int data_port = 1511;
    // The performers after the first walk in at this frame (0: there from the start): Motive
    // describes them and streams them from then on, and that frame says the tracked models
    // changed (unless flag_models_changed is false: a client must then tell by the unknown
    // skeleton id).
    int late_from = 0;
    bool flag_models_changed = true;
};
struct NatNetSendCounters : NetworkSendCounters {
    std::int64_t clients = 0;
};

// Serves the performer as Motive does on host:port (its command port; 0: a free one,
// `listening` is told which): waits for a client's NAT_CONNECT, then plays the frames to
// every connected client, answering requests meanwhile, until the end (or forever with
// loop) or a stop. Throws Error when the port cannot be bound or no client
// came within wait_s.
NatNetSendCounters serve_natnet(const NatNetPerformer& performer, const std::string& host, int port,
                                const NatNetSendOptions& options, std::stop_token stop,
                                const std::function<void(int)>& listening = {});
// Several performers, as Motive streams several skeletons: performer k the skeleton
// "<skeleton>k+1" (the first "<skeleton>"), at the first one's rate, until the longest ends
// (one that ended holds its last pose); extra_skeletons is not read.
NatNetSendCounters serve_natnet(std::span<const NatNetPerformer* const> performers, const std::string& host, int port,
                                const NatNetSendOptions& options, std::stop_token stop,
                                const std::function<void(int)>& listening = {});

}  // namespace kinedex::sim
