#include "core/kinematics.hpp"

#include "core/joints.hpp"
#include "core/rotation.hpp"

namespace kinedex {
namespace {

Eigen::Matrix3d local_rotation(const SkeletonNode& n, const float* channels) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    if (channels)
        for (const auto& r : n.rotation) m = m * axis_rotation(r.axis, channels[r.channel]);
    if (n.bone_end) m = n.axis * m * n.axis.transpose();  // ASF: rotate about the bone's own axes
    return m;
}

Eigen::Vector3d local_translation(const SkeletonNode& n, const float* channels) {
    Eigen::Vector3d t = n.offset;
    if (channels)
        for (int a = 0; a < 3; ++a)
            if (n.translation[a] >= 0) t[a] = (n.bone_end ? n.offset[a] : 0.0) + channels[n.translation[a]];
    return t;
}

void forward(const Skeleton& sk, const float* channels, std::vector<Eigen::Matrix3d>& rot,
             std::vector<Eigen::Vector3d>& pos) {
    const std::size_t n = sk.nodes.size();
    rot.resize(n);
    pos.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const SkeletonNode& node = sk.nodes[i];
        const Eigen::Matrix3d local = local_rotation(node, channels);
        if (node.parent < 0) {
            rot[i] = local;
            pos[i] = local_translation(node, channels);
            continue;
        }
        const Eigen::Matrix3d& pr = rot[node.parent];
        rot[i] = pr * local;
        if (node.bone_end) {
            // ASF: the bone vector is fixed in the bone's own rotated frame.
            pos[i] = pos[node.parent] + rot[i] * node.offset;
        } else {
            pos[i] = pos[node.parent] + pr * local_translation(node, channels);
        }
    }
}

Vec3 to_vec3(const Eigen::Vector3d& p, bool z_up) {
    // Z-up to Y-up: a rotation of -90 degrees about X, (x, y, z) -> (x, z, -y).
    if (z_up) return {static_cast<float>(p.x()), static_cast<float>(p.z()), static_cast<float>(-p.y())};
    return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

}  // namespace

void node_positions(const Skeleton& sk, const float* channels, std::vector<Eigen::Vector3d>& out) {
    std::vector<Eigen::Matrix3d> rot;
    forward(sk, channels, rot, out);
}

void pose_frame(const Skeleton& sk, const RigMap& map, const float* channels, bool z_up, FkScratch& s,
                Vec3* out) {
    forward(sk, channels, s.rotation, s.position);
    for (std::size_t j = 0; j < kJointCount; ++j) out[j] = to_vec3(s.position[map.node[j]], z_up);
    if (map.headtop_extrapolation > 0) {
        const Eigen::Vector3d& h = s.position[map.node[head]];
        const Eigen::Vector3d& n = s.position[map.node[neck]];
        out[headtop] = to_vec3(h + (h - n) * map.headtop_extrapolation, z_up);
    }
}

bool detect_z_up(const Skeleton& sk, const RigMap& map, const float* first_frame) {
    std::vector<Eigen::Vector3d> p;
    node_positions(sk, first_frame, p);
    Eigen::Vector3d feet = 0.5 * (p[map.node[lankle]] + p[map.node[rankle]]);
    Eigen::Vector3d up = p[map.node[head]] - feet;
    return std::abs(up.z()) > std::abs(up.y()) && up.z() > 0;
}

Poses compute_poses(const Motion& m, const RigMap& map, UpAxis up) {
    Poses poses;
    poses.fps = m.fps;
    poses.frames = m.frames;
    poses.joints.resize(static_cast<std::size_t>(m.frames) * kJointCount);
    const bool z_up = up == UpAxis::z || (up == UpAxis::automatic && m.frames > 0 &&
                                          detect_z_up(m.skeleton, map, m.frame(0)));
    FkScratch scratch;
    for (int f = 0; f < m.frames; ++f) pose_frame(m.skeleton, map, m.frame(f), z_up, scratch, poses.frame(f));
    return poses;
}

}  // namespace kinedex
