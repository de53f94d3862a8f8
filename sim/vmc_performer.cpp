#include "kinedex/sim/vmc_performer.hpp"

#include <lo/lo.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <chrono>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>

#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/rotation.hpp"
#include "kinedex/sim/paced_frames.hpp"
#include "kinedex/sim/udp_sender.hpp"

namespace kinedex::sim {
namespace {

using B = HumanoidBone;

// Which standard joint each bone stands at, and which joint's placement its rotation
// carries (the next joint down its chain; -1: the bone's parent's rotation).
struct BonePlacement {
    B bone;
    Joint at;
    int carries;
};
// Spine sits on the hips (no length of its own) so that Chest and UpperChest can stand at
// the belly and the chest, the joints the receiver takes them for.
constexpr BonePlacement kPlacements[] = {
    {B::hips, root, lhip},
    {B::spine, root, belly},
    {B::chest, belly, chest},
    {B::upper_chest, chest, neck},
    {B::neck, neck, head},
    {B::head, head, headtop},
    {B::left_upper_leg, lhip, lknee},
    {B::left_lower_leg, lknee, lankle},
    {B::left_foot, lankle, ltoes},
    {B::left_toes, ltoes, -1},
    {B::right_upper_leg, rhip, rknee},
    {B::right_lower_leg, rknee, rankle},
    {B::right_foot, rankle, rtoes},
    {B::right_toes, rtoes, -1},
    {B::left_shoulder, lclavicle, lshoulder},
    {B::left_upper_arm, lshoulder, lelbow},
    {B::left_lower_arm, lelbow, lwrist},
    {B::left_hand, lwrist, lfingers},
    {B::left_middle_proximal, lfingers, -1},
    {B::right_shoulder, rclavicle, rshoulder},
    {B::right_upper_arm, rshoulder, relbow},
    {B::right_lower_arm, relbow, rwrist},
    {B::right_hand, rwrist, rfingers},
    {B::right_middle_proximal, rfingers, -1},
};
static_assert(std::size(kPlacements) == kHumanoidBoneCount);

struct WorldPose {
    std::vector<Eigen::Matrix3d> rotation;  // per node
    std::vector<Eigen::Vector3d> position;
};

void forward_kinematics(const Skeleton& sk, const float* ch, WorldPose& out) {
    const std::size_t n = sk.nodes.size();
    out.rotation.resize(n);
    out.position.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const SkeletonNode& node = sk.nodes[i];
        const Eigen::Matrix3d local = local_rotation(node, ch);
        if (node.parent < 0) {
            out.rotation[i] = local;
            for (int a = 0; a < 3; ++a)
                out.position[i][a] =
                    node.offset[a] * (node.bone_end ? 1.0 : 0.0) +
                    (node.translation[a] >= 0 ? ch[node.translation[a]] : (node.bone_end ? 0.0 : node.offset[a]));
            continue;
        }
        const int p = node.parent;
        out.rotation[i] = out.rotation[p] * local;
        out.position[i] = out.position[p] + (node.bone_end ? out.rotation[i] : out.rotation[p]) * node.offset;
    }
}

UnityPose to_unity(const Eigen::Vector3d& p, const Eigen::Matrix3d& r) {
    // Right-handed to Unity: the X axis mirrored (humanoid_rig.hpp), on w, x, y, z.
    const Eigen::Quaterniond q(r);
    float wxyz[4] = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
                     static_cast<float>(q.z())};
    mirror_x_quaternion_wxyz(wxyz);
    float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
    mirror_x_position(xyz);
    return {{xyz[0], xyz[1], xyz[2]}, {wxyz[1], wxyz[2], wxyz[3], wxyz[0]}};
}

}  // namespace

VmcPerformer::VmcPerformer(const Motion& m, const RigMap& rig, bool z_up) : fps_(m.fps) {
    const Skeleton& sk = m.skeleton;
    Eigen::Matrix3d world = Eigen::Matrix3d::Identity();
    if (z_up) world << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // (x, y, z) -> (x, z, -y), as the kinematics turn it
    WorldPose pose;
    // Unity's unit is the metre: a body whose legs are not 0.3-3 units long is rescaled to
    // legs of 0.9 m (the receiver's features do not depend on size, a user's avatar may).
    double scale = 1;
    if (m.frames > 0) {
        forward_kinematics(sk, m.frame(0), pose);
        auto at = [&](Joint j) { return pose.position[static_cast<std::size_t>(rig.node[j])]; };
        const double leg = (at(lhip) - at(lknee)).norm() + (at(lknee) - at(lankle)).norm();
        if (leg > 0 && (leg < 0.3 || leg > 3)) scale = 0.9 / leg;
    }
    frames_.resize(static_cast<std::size_t>(m.frames));
    std::array<Eigen::Vector3d, kJointCount> point;
    std::array<Eigen::Matrix3d, kJointCount> placing;
    std::array<std::vector<int>, kHumanoidBoneCount> children;
    for (int b = 0; b < kHumanoidBoneCount; ++b)
        if (kHumanoidBones[b].parent >= 0) children[kHumanoidBones[b].parent].push_back(b);
    std::array<Eigen::Vector3d, kHumanoidBoneCount> child_offset;  // in the parent's frame, the first frame's
    for (int f = 0; f < m.frames; ++f) {
        forward_kinematics(sk, m.frame(f), pose);
        for (std::size_t j = 0; j < kJointCount; ++j) {
            const int node = rig.node[j];
            point[j] = world * pose.position[static_cast<std::size_t>(node)] * scale;
            // The rotation that places this joint: an ASF bone's own, a BVH joint's parent's.
            const SkeletonNode& n = sk.nodes[static_cast<std::size_t>(node)];
            const int placer = n.bone_end || n.parent < 0 ? node : n.parent;
            placing[j] = world * pose.rotation[static_cast<std::size_t>(placer)];
        }
        if (rig.headtop_extrapolation > 0) {
            point[headtop] = point[head] + (point[head] - point[neck]) * rig.headtop_extrapolation;
            placing[headtop] = placing[head];
        }
        // Each bone's rotation: on the first frame the source's own (placing the joint
        // below); after it, the rotation that best carries the first frame's offsets of its
        // children to where the children are now (Wahba's problem, solved by SVD), nudged
        // towards the source's so that the twist about a single child follows the source.
        // Chains the humanoid rig collapses then still put every joint where it is.
        std::array<Eigen::Matrix3d, kHumanoidBoneCount> rotation;
        for (const BonePlacement& b : kPlacements) {
            const int i = static_cast<int>(b.bone);
            const Eigen::Matrix3d source = b.carries >= 0 ? placing[b.carries] : rotation[kHumanoidBones[i].parent];
            if (f == 0) {
                rotation[i] = source;
                for (int c : children[i])
                    child_offset[c] = source.transpose() * (point[kPlacements[c].at] - point[b.at]);
                continue;
            }
            Eigen::Matrix3d fit = Eigen::Matrix3d::Zero();
            double weight = 0;
            for (int c : children[i]) {
                fit += (point[kPlacements[c].at] - point[b.at]) * child_offset[c].transpose();
                weight += child_offset[c].squaredNorm();
            }
            fit += 1e-3 * (weight > 0 ? weight : 1.0) * source;
            const Eigen::JacobiSVD<Eigen::Matrix3d> svd(fit, Eigen::ComputeFullU | Eigen::ComputeFullV);
            Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
            d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
            rotation[i] = svd.matrixU() * d * svd.matrixV().transpose();
        }
        VmcFramePoses& out = frames_[static_cast<std::size_t>(f)];
        // The root at the floor below the hips, facing as the world does.
        const Eigen::Vector3d floor(point[root].x(), 0, point[root].z());
        out.root = to_unity(floor, Eigen::Matrix3d::Identity());
        for (const BonePlacement& b : kPlacements) {
            const int i = static_cast<int>(b.bone);
            const int parent = kHumanoidBones[i].parent;
            if (parent < 0) {
                out.bones[i] = to_unity(point[b.at] - floor, rotation[i]);
                continue;
            }
            const Joint parent_at = kPlacements[parent].at;
            out.bones[i] = to_unity(rotation[parent].transpose() * (point[b.at] - point[parent_at]),
                                    rotation[parent].transpose() * rotation[i]);
        }
    }
}

std::vector<std::vector<std::uint8_t>> vmc_frame_packets(const VmcFramePoses& f, double sender_time, bool loose) {
    std::vector<lo_message> messages;
    auto pose_message = [&messages](const char* name, const UnityPose& p) {
        lo_message m = lo_message_new();
        lo_message_add_string(m, name);
        for (float v : p.p) lo_message_add_float(m, v);
        for (float v : p.q) lo_message_add_float(m, v);
        messages.push_back(m);
    };
    // The clock first: a loose sender's frame then opens with it.
    const bool timed = sender_time >= 0;
    if (timed) {
        lo_message t = lo_message_new();
        lo_message_add_float(t, static_cast<float>(sender_time));
        messages.push_back(t);
    }
    pose_message("root", f.root);
    for (int b = 0; b < kHumanoidBoneCount; ++b) pose_message(std::string(kHumanoidBones[b].name).c_str(), f.bones[b]);
    auto path_of = [timed](std::size_t i) {
        const std::size_t root = timed ? 1 : 0;
        return timed && i == 0 ? "/VMC/Ext/T" : i == root ? "/VMC/Ext/Root/Pos" : "/VMC/Ext/Bone/Pos";
    };
    std::vector<std::vector<std::uint8_t>> out;
    auto serialise = [&out](void* data, std::size_t size) {
        out.emplace_back(static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
        std::free(data);
    };
    if (loose) {
        for (std::size_t i = 0; i < messages.size(); ++i) {
            std::size_t size = 0;
            void* data = lo_message_serialise(messages[i], path_of(i), nullptr, &size);
            serialise(data, size);
            lo_message_free(messages[i]);
        }
        return out;
    }
    lo_bundle bundle = lo_bundle_new(LO_TT_IMMEDIATE);
    for (std::size_t i = 0; i < messages.size(); ++i) lo_bundle_add_message(bundle, path_of(i), messages[i]);
    std::size_t size = 0;
    void* data = lo_bundle_serialise(bundle, nullptr, &size);
    serialise(data, size);
    lo_bundle_free_recursive(bundle);
    return out;
}

SendCounters send_vmc(const VmcPerformer& performer, const std::string& host, int port, const SendOptions& o,
                      std::stop_token stop) {
    UdpSender socket(host, port);
    std::mt19937_64 rng(o.seed);
    const PacingCounters c = play_paced(
        performer.frames(), performer.fps(), {o.speed, o.loop, o.jitter_ms, o.drop, o.reorder}, rng, stop,
        // The sender's clock is the frame's time in the performance.
        [&](int i, std::int64_t, double t) {
            return vmc_frame_packets(performer.frame(i), o.send_time ? t : -1, o.loose);
        },
        [&socket](const Datagrams& packets) {
            for (const auto& p : packets) socket.send(p);
        });
    return {c.frames, c.dropped, c.reordered};
}

}  // namespace kinedex::sim
