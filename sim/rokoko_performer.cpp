#include "kinedex/sim/rokoko_performer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <nlohmann/json.hpp>
#include <random>

#include "kinedex/sim/paced_frames.hpp"
#include "kinedex/sim/udp_sender.hpp"

namespace kinedex::sim {
namespace {

using B = HumanoidBone;

struct JointSource {
    const char* name;
    B bone;
    std::array<float, 4> t_pose;  // Studio's world rotation in T-pose (x, y, z, w)
};
// Studio's joints, the humanoid bone each is sent from, and Studio's T-pose rotations as
// Rokoko's Unity plugin has them (Actor.cs, SmartsuitTPose; "spine" is its Spine, "chest"
// its UpperChest, RokokoHelper.cs).
constexpr float h = 0.70710678f;
const JointSource kJoints[kRokokoJoints] = {
    {"hip", B::hips, {0, 0, 0, 1}},
    {"spine", B::chest, {0, 0, 1, 0}},
    {"chest", B::upper_chest, {0, 0, 1, 0}},
    {"neck", B::neck, {0, 0, 1, 0}},
    {"head", B::head, {0, 0, 1, 0}},
    {"leftShoulder", B::left_shoulder, {0, 0, h, -h}},
    {"leftUpperArm", B::left_upper_arm, {-0.5f, -0.5f, 0.5f, -0.5f}},
    {"leftLowerArm", B::left_lower_arm, {-0.5f, -0.5f, 0.5f, -0.5f}},
    {"leftHand", B::left_hand, {-0.5f, -0.5f, 0.5f, -0.5f}},
    {"rightShoulder", B::right_shoulder, {0, 0, h, h}},
    {"rightUpperArm", B::right_upper_arm, {0.5f, -0.5f, 0.5f, 0.5f}},
    {"rightLowerArm", B::right_lower_arm, {0.5f, -0.5f, 0.5f, 0.5f}},
    {"rightHand", B::right_hand, {0.5f, -0.5f, 0.5f, 0.5f}},
    {"leftUpLeg", B::left_upper_leg, {0, h, 0, h}},
    {"leftLeg", B::left_lower_leg, {0, h, 0, h}},
    {"leftFoot", B::left_foot, {0, h, -h, 0}},
    {"leftToe", B::left_toes, {0, h, -h, 0}},
    {"rightUpLeg", B::right_upper_leg, {0, -h, 0, h}},
    {"rightLeg", B::right_lower_leg, {0, -h, 0, h}},
    {"rightFoot", B::right_foot, {0, -h, h, 0}},
    {"rightToe", B::right_toes, {0, -h, h, 0}},
    {"leftMiddleProximal", B::left_middle_proximal, {-0.5f, -0.5f, 0.5f, -0.5f}},
    {"rightMiddleProximal", B::right_middle_proximal, {0.5f, -0.5f, 0.5f, 0.5f}},
};

Eigen::Quaternionf quaternion(const std::array<float, 4>& xyzw) {
    return {xyzw[3], xyzw[0], xyzw[1], xyzw[2]};
}

}  // namespace

const char* rokoko_joint_name(int joint) {
    return kJoints[joint].name;
}

RokokoPerformer::RokokoPerformer(const VmcPerformer& performer) : fps_(performer.fps()) {
    frames_.resize(static_cast<std::size_t>(performer.frames()));
    for (int f = 0; f < performer.frames(); ++f) {
        const VmcFramePoses& in = performer.frame(f);
        RokokoFramePose& out = frames_[static_cast<std::size_t>(f)];
        for (int j = 0; j < kRokokoJoints; ++j) {
            const UnityPose& w = in.world[static_cast<int>(kJoints[j].bone)];
            // The bone's turn from the T-pose applied to Studio's T-pose rotation.
            const Eigen::Quaternionf q = (quaternion(w.q) * quaternion(kJoints[j].t_pose)).normalized();
            out.joints[j] = {w.p, {q.x(), q.y(), q.z(), q.w()}};
        }
    }
    if (!frames_.empty()) hip_height_ = frames_[0].joints[0].p[1];
}

std::vector<std::uint8_t> rokoko_datagram(const std::vector<RokokoActor>& actors, double timestamp, double fps) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const RokokoActor& a : actors) {
        nlohmann::ordered_json body = nlohmann::ordered_json::object();
        for (int j = 0; j < kRokokoJoints; ++j) {
            const RokokoJointFrame& p = a.pose->joints[j];
            body[kJoints[j].name] = {{"position", {{"x", p.p[0]}, {"y", p.p[1]}, {"z", p.p[2]}}},
                                     {"rotation", {{"x", p.q[0]}, {"y", p.q[1]}, {"z", p.q[2]}, {"w", p.q[3]}}}};
        }
        list.push_back({{"name", a.name},
                        {"color", {255, 128, 0}},
                        {"meta",
                         {{"hasGloves", false},
                          {"hasLeftGlove", false},
                          {"hasRightGlove", false},
                          {"hasBody", true},
                          {"hasFace", false}}},
                        {"dimensions", {{"totalHeight", a.hip_height * 1.9f}, {"hipHeight", a.hip_height}}},
                        {"body", std::move(body)}});
    }
    const nlohmann::ordered_json doc = {
        {"version", 3},
        {"fps", fps},
        {"scene", {{"timestamp", timestamp}, {"actors", std::move(list)}, {"props", nlohmann::ordered_json::array()}}}};
    const std::string text = doc.dump();
    return {text.begin(), text.end()};
}

RokokoSendCounters send_rokoko(const RokokoPerformer& performer, const std::string& host, int port,
                               const RokokoSendOptions& o, std::stop_token stop) {
    const RokokoPerformer* one[] = {&performer};
    return send_rokoko(one, host, port, o, std::move(stop));
}

std::string rokoko_actor_name(const std::string& first, int k) {
    return k == 0 ? first : first + std::to_string(k + 1);
}

RokokoSendCounters send_rokoko(std::span<const RokokoPerformer* const> performers, const std::string& host, int port,
                               const RokokoSendOptions& o, std::stop_token stop) {
    assert(!performers.empty());
    const RokokoPerformer& first = *performers.front();
    int frames = 0;
    std::vector<std::string> names;
    for (const RokokoPerformer* p : performers) {
        frames = std::max(frames, p->frames());
        names.push_back(rokoko_actor_name(o.actor, static_cast<int>(names.size())));
    }
    UdpSender socket(host, port);
    RokokoSendCounters counters;
    static_cast<NetworkSendCounters&>(counters) = play_network(
        frames, first.fps(), o, stop,
        [&](int i, std::int64_t, double t) {
            std::vector<RokokoActor> actors;
            for (std::size_t k = 0; k < performers.size(); ++k)
                if (i < performers[k]->frames())  // this one's motion has not ended
                    actors.push_back({names[k], &performers[k]->frame(i), performers[k]->hip_height()});
            Datagrams datagrams{rokoko_datagram(actors, t, first.fps())};
            // Every frame made is sent (a held back one later), whole or cut short.
            counters.largest_datagram =
                std::max(counters.largest_datagram, static_cast<std::int64_t>(datagrams.front().size()));
            return datagrams;
        },
        [&](const std::vector<std::uint8_t>& d) { socket.send(d); });
    return counters;
}

}  // namespace kinedex::sim
