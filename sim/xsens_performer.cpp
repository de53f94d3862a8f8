#include "kinedex/sim/xsens_performer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cstring>
#include <random>
#include <thread>

#include "kinedex/sim/paced_frames.hpp"
#include "kinedex/sim/placed_pose.hpp"
#include "kinedex/sim/udp_sender.hpp"

namespace kinedex::sim {
namespace {

using B = HumanoidBone;

// The humanoid bone each MVN segment is sent from, by id - 1; L3 (-1) is made between.
constexpr B kFromBone[kMvnSegments] = {
    B::hips,           B::spine,          B::spine,           B::chest,           B::upper_chest,     B::neck,
    B::head,           B::right_shoulder, B::right_upper_arm, B::right_lower_arm, B::right_hand,      B::left_shoulder,
    B::left_upper_arm, B::left_lower_arm, B::left_hand,       B::right_upper_leg, B::right_lower_leg, B::right_foot,
    B::right_toes,     B::left_upper_leg, B::left_lower_leg,  B::left_foot,       B::left_toes};
constexpr int kL3 = 2;

// Right-handed Y up to MVN's Z up, X forward: (x, y, z) becomes (z, x, y), the body facing
// +Z (Unity's forward) then facing +X.
std::array<float, 3> to_mvn(const Eigen::Vector3d& v) {
    return {static_cast<float>(v.z()), static_cast<float>(v.x()), static_cast<float>(v.y())};
}
std::array<float, 4> to_mvn(const Eigen::Quaterniond& q) {
    return {static_cast<float>(q.w()), static_cast<float>(q.z()), static_cast<float>(q.x()), static_cast<float>(q.y())};
}

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}
void put_float(std::vector<std::uint8_t>& out, float f) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &f, 4);
    put32(out, bits);
}

}  // namespace

XsensPerformer::XsensPerformer(const VmcPerformer& performer) : fps_(performer.fps()) {
    frames_.resize(static_cast<std::size_t>(performer.frames()));
    for (int f = 0; f < performer.frames(); ++f) {
        const std::array<PlacedPose, kHumanoidBoneCount> world = world_poses(performer.frame(f));
        MvnFramePose& out = frames_[static_cast<std::size_t>(f)];
        for (int s = 0; s < kMvnSegments; ++s) {
            const PlacedPose& w = world[static_cast<int>(kFromBone[s])];
            out.p[s] = to_mvn(w.p);
            out.q[s] = to_mvn(w.q);
        }
        // L3 halfway up the spine bone, turned as it is.
        const PlacedPose& spine = world[static_cast<int>(B::spine)];
        out.p[kL3] = to_mvn(0.5 * (spine.p + world[static_cast<int>(B::chest)].p));
    }
}

std::vector<std::vector<std::uint8_t>> mvn_pose_datagrams(const MvnFramePose& pose, std::uint32_t sample,
                                                          std::uint32_t time_ms, int character, int per_datagram) {
    std::vector<std::vector<std::uint8_t>> out;
    const int per = per_datagram < 1 ? kMvnSegments : per_datagram;
    for (int first = 0, index = 0; first < kMvnSegments; first += per, ++index) {
        const int count = std::min(per, kMvnSegments - first);
        const bool last = first + count >= kMvnSegments;
        std::vector<std::uint8_t> d = {'M', 'X', 'T', 'P', '0', '2'};
        put32(d, sample);
        d.push_back(static_cast<std::uint8_t>(index | (last ? 0x80 : 0)));
        d.push_back(static_cast<std::uint8_t>(count));
        put32(d, time_ms);
        d.push_back(static_cast<std::uint8_t>(character));
        d.push_back(kMvnSegments);  // body segments
        d.push_back(0);             // props
        d.push_back(0);             // finger tracking segments
        d.push_back(0);             // reserved
        d.push_back(0);
        const std::uint32_t payload = static_cast<std::uint32_t>(count) * 32;
        d.push_back(static_cast<std::uint8_t>(payload >> 8));
        d.push_back(static_cast<std::uint8_t>(payload));
        for (int s = first; s < first + count; ++s) {
            put32(d, static_cast<std::uint32_t>(s + 1));
            for (float v : pose.p[s]) put_float(d, v);
            for (float v : pose.q[s]) put_float(d, v);
        }
        out.push_back(std::move(d));
    }
    return out;
}

XsensSendCounters send_xsens(const XsensPerformer& performer, const std::string& host, int port,
                             const XsensSendOptions& o, std::stop_token stop) {
    const XsensPerformer* one[] = {&performer};
    return send_xsens(one, host, port, o, std::move(stop));
}

XsensSendCounters send_xsens(std::span<const XsensPerformer* const> performers, const std::string& host, int port,
                             const XsensSendOptions& o, std::stop_token stop) {
    assert(!performers.empty());
    int frames = 0;
    for (const XsensPerformer* p : performers) frames = std::max(frames, p->frames());
    UdpSender socket(host, port);
    XsensSendCounters counters;
    static_cast<NetworkSendCounters&>(counters) = play_network(
        frames, performers.front()->fps(), o, stop,
        [&](int i, std::int64_t sent, double t) {
            Datagrams all;
            for (std::size_t k = 0; k < performers.size(); ++k) {
                if (i >= performers[k]->frames()) continue;  // this one's motion has ended
                for (auto& d : mvn_pose_datagrams(performers[k]->frame(i), static_cast<std::uint32_t>(sent),
                                                  static_cast<std::uint32_t>(std::lround(t * 1000)),
                                                  o.character + static_cast<int>(k), o.per_datagram))
                    all.push_back(std::move(d));
            }
            return all;
        },
        [&](const std::vector<std::uint8_t>& d) {
            socket.send(d);
            ++counters.datagrams;
        });
    return counters;
}

}  // namespace kinedex::sim
