// Any motion file played as Rokoko Studio's live stream plays an actor: JSON v3, one
// datagram a frame ({"version": 3, "fps", "scene": {"timestamp", "actors": [{"name",
// "meta", "dimensions", "body": {joint: {"position", "rotation"}}}], "props": []}}), each
// joint's world pose in Unity's axes (left-handed, Y up, metres), its rotation Studio's
// T-pose rotation turned by the bone's turn from the T-pose; several actors a datagram;
// faults injected on purpose (drops, reordering, truncation). The joints come from the VMC
// performer's humanoid bones in the world (Studio's "spine" at the belly, "chest" at the
// chest). An encoder of its own, independent of drivers/rokoko_decoder.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <stop_token>
#include <string>
#include <vector>

#include "kinedex/sim/network_send.hpp"
#include "kinedex/sim/vmc_performer.hpp"

namespace kinedex::sim {

// Studio's body joints sent, in the order of Rokoko's Unity plugin (JsonLiveSerializerV3.cs).
inline constexpr int kRokokoJoints = 23;

struct RokokoJointFrame {
    std::array<float, 3> p{};            // metres, Unity's axes
    std::array<float, 4> q{0, 0, 0, 1};  // x, y, z, w: the joint's world rotation
};
struct RokokoFramePose {
    std::array<RokokoJointFrame, kRokokoJoints> joints;
};

// The joint's name in Studio's JSON, by index.
const char* rokoko_joint_name(int joint);

class RokokoPerformer {
public:
    explicit RokokoPerformer(const VmcPerformer& performer);
    int frames() const { return static_cast<int>(frames_.size()); }
    double fps() const { return fps_; }
    const RokokoFramePose& frame(int i) const { return frames_[static_cast<std::size_t>(i)]; }
    float hip_height() const { return hip_height_; }

private:
    std::vector<RokokoFramePose> frames_;
    double fps_;
    float hip_height_ = 0;
};

struct RokokoActor {
    std::string name;
    const RokokoFramePose* pose = nullptr;
    float hip_height = 1;
};
// One datagram of Studio's JSON v3 with these actors (in that order).
std::vector<std::uint8_t> rokoko_datagram(const std::vector<RokokoActor>& actors, double timestamp, double fps);

// A datagram cut short is invalid JSON.
struct RokokoSendOptions : NetworkSendOptions {
    std::string actor = "Performer";
};
struct RokokoSendCounters : NetworkSendCounters {
    std::int64_t largest_datagram = 0;
};

// Plays the performer to host:port over UDP until its end (or forever with loop) or a stop.
RokokoSendCounters send_rokoko(const RokokoPerformer& performer, const std::string& host, int port,
                               const RokokoSendOptions& options, std::stop_token stop);
// Several performers in one stream, as Studio sends several actors: every performer's pose
// in each datagram (performer k as the actor rokoko_actor_name(options.actor, k)), at the
// first one's rate, until the longest ends.
RokokoSendCounters send_rokoko(std::span<const RokokoPerformer* const> performers, const std::string& host, int port,
                               const RokokoSendOptions& options, std::stop_token stop);
// The k-th performer's actor: `first` for the first, then first + "2", first + "3" ...
std::string rokoko_actor_name(const std::string& first, int k);

}  // namespace kinedex::sim
