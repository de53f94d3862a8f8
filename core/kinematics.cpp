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

}  // namespace

void node_positions(const Skeleton& sk, const float* channels, std::vector<Eigen::Vector3d>& out) {
    std::vector<Eigen::Matrix3d> rot;
    forward(sk, channels, rot, out);
}

std::vector<int> JointOutput::keep(const Skeleton& sk, const RigMap& map, bool up_z) {
    z_up = up_z;
    headtop_extrapolation = map.headtop_extrapolation;
    std::vector<char> needed(sk.nodes.size(), 0);
    for (int n : map.node)
        for (int a = n; a >= 0 && !needed[a]; a = sk.nodes[a].parent) needed[a] = 1;
    std::vector<int> slots(sk.nodes.size(), -1);
    int next = 0;
    for (std::size_t i = 0; i < sk.nodes.size(); ++i)
        if (needed[i]) slots[i] = next++;
    for (std::size_t j = 0; j < kJointCount; ++j) slot[j] = slots[map.node[j]];
    head = slots[map.node[kinedex::head]];
    neck = slots[map.node[kinedex::neck]];
    return slots;
}

void JointOutput::write(const Eigen::Vector3f* pos, Vec3* out) const {
    // Z-up to Y-up: a rotation of -90 degrees about X, (x, y, z) -> (x, z, -y).
    auto to_vec = [this](const Eigen::Vector3f& p) {
        return z_up ? Vec3{p.x(), p.z(), -p.y()} : Vec3{p.x(), p.y(), p.z()};
    };
    for (std::size_t j = 0; j < kJointCount; ++j) out[j] = to_vec(pos[slot[j]]);
    if (headtop_extrapolation > 0) {
        const Eigen::Vector3f& h = pos[head];
        out[headtop] = to_vec(h + (h - pos[neck]) * headtop_extrapolation);
    }
}

FkPlan::FkPlan(const Skeleton& sk, const RigMap& map, bool z_up) : channel_count_(sk.channel_count) {
    for_each_kept(sk, output_.keep(sk, map, z_up), [&](std::size_t i, int parent) {
        const SkeletonNode& sn = sk.nodes[i];
        Node n;
        n.parent = parent;
        n.bone_end = sn.bone_end;
        // Frames are carried as H = G C (global rotation times the node's axis): then
        // H_k = H_parent (C_parent^T C_k) R_k, with the constant C_parent^T C_k often the
        // identity (a bone sharing its parent's axes), and the bone vector taken in the
        // node's own axes, C_k^T offset. Cheaper than G_p C R C^T, and the same rotations.
        const Eigen::Matrix3d c = sn.bone_end ? sn.axis : Eigen::Matrix3d::Identity();
        const Eigen::Matrix3d cp =
            sn.parent >= 0 && sk.nodes[sn.parent].bone_end ? sk.nodes[sn.parent].axis : Eigen::Matrix3d::Identity();
        const Eigen::Matrix3d d = cp.transpose() * c;
        n.has_axis = !d.isApprox(Eigen::Matrix3d::Identity(), 1e-12);
        n.axis = d.cast<float>();
        n.axis_t = cp.transpose().cast<float>();  // parent's C^T, for translations in the parent's frame
        // The root's offset stays in world axes: it places the root, it is not a bone.
        n.offset =
            (sn.bone_end && sn.parent >= 0 ? Eigen::Vector3d(c.transpose() * sn.offset) : sn.offset).cast<float>();
        n.translation = sn.translation;
        for (const auto& r : sn.rotation)
            if (n.rotations < 4) n.rotation[n.rotations++] = r;
        nodes_.push_back(n);
    });
    rot_.resize(nodes_.size());
    pos_.resize(nodes_.size());
    values_ = Eigen::ArrayXf::Zero(channel_count_);
    sin_ = Eigen::ArrayXf::Zero(channel_count_);
    cos_ = Eigen::ArrayXf::Ones(channel_count_);
}

namespace {
// M = M * R(axis, angle), in place, from the angle's sine and cosine.
inline void rotate_columns(Eigen::Matrix3f& m, Axis axis, float s, float c) {
    const int i = axis == Axis::x ? 1 : axis == Axis::y ? 2 : 0;  // the two columns mixed
    const int j = axis == Axis::x ? 2 : axis == Axis::y ? 0 : 1;
    const Eigen::Vector3f a = m.col(i), b = m.col(j);
    m.col(i) = a * c + b * s;
    m.col(j) = b * c - a * s;
}
}  // namespace

void FkPlan::run(const float* channels, Vec3* out) {
    if (channels && channel_count_ > 0) {
        values_ = Eigen::Map<const Eigen::ArrayXf>(channels, channel_count_);
        sin_ = values_.sin();
        cos_ = values_.cos();
    } else {
        values_.setZero();
        sin_.setZero();
        cos_.setOnes();
    }
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        const Node& n = nodes_[i];
        Eigen::Matrix3f m = n.parent < 0 ? Eigen::Matrix3f::Identity() : rot_[n.parent];
        if (n.has_axis) m = m * n.axis;
        for (int k = 0; k < n.rotations; ++k) {
            const int c = n.rotation[k].channel;
            rotate_columns(m, n.rotation[k].axis, sin_[c], cos_[c]);
        }
        rot_[i] = m;
        if (n.parent < 0) {
            // The root's point: its offset (ASF: in world axes) plus its translation channels.
            Eigen::Vector3f t = n.offset;
            for (int a = 0; a < 3 && channels; ++a)
                if (n.translation[a] >= 0) t[a] = (n.bone_end ? n.offset[a] : 0.0f) + values_[n.translation[a]];
            pos_[i] = t;
        } else if (n.bone_end) {
            pos_[i] = pos_[n.parent] + m * n.offset;
        } else {
            Eigen::Vector3f t = n.offset;  // the rest pose keeps the offsets
            for (int a = 0; a < 3 && channels; ++a)
                if (n.translation[a] >= 0) t[a] = values_[n.translation[a]];
            pos_[i] = pos_[n.parent] + rot_[n.parent] * (n.axis_t * t);
        }
    }
    output_.write(pos_.data(), out);
}

bool detect_z_up(const Skeleton& sk, const RigMap& map, const float* first_frame) {
    std::vector<Eigen::Vector3d> p;
    node_positions(sk, first_frame, p);
    Eigen::Vector3d feet = 0.5 * (p[map.node[lankle]] + p[map.node[rankle]]);
    Eigen::Vector3d up = p[map.node[head]] - feet;
    return std::abs(up.z()) > std::abs(up.y()) && up.z() > 0;
}

bool is_z_up(const Motion& m, const RigMap& map, UpAxis up) {
    return up == UpAxis::z || (up == UpAxis::automatic && m.frames > 0 && detect_z_up(m.skeleton, map, m.frame(0)));
}

Poses compute_poses(const Motion& m, const RigMap& map, UpAxis up) {
    Poses poses;
    poses.fps = m.fps;
    poses.frames = m.frames;
    poses.joints.resize(static_cast<std::size_t>(m.frames) * kJointCount);
    FkPlan plan(m.skeleton, map, is_z_up(m, map, up));
    for (int f = 0; f < m.frames; ++f) plan.run(m.frame(f), poses.frame(f));
    return poses;
}

}  // namespace kinedex
