#include "core/rotation_fk.hpp"

#include "core/kinematics.hpp"

namespace kinedex {

RotationFkPlan::RotationFkPlan(const Skeleton& sk, const RigMap& map, bool z_up) {
    for_each_kept(sk, output_.keep(sk, map, z_up), [&](std::size_t i, int parent) {
        const SkeletonNode& sn = sk.nodes[i];
        nodes_.push_back({parent, static_cast<int>(i), sn.bone_end, sn.offset.cast<float>()});
    });
    rot_.resize(nodes_.size());
    pos_.resize(nodes_.size());
}

namespace {
// Quaternions composed and applied directly: fewer operations per joint than
// rotation matrices, and no normalization, which the frame's producer owes (unit quaternions).
inline Quaternion operator*(const Quaternion& a, const Quaternion& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

// q v q*, as v + 2w (u x v) + 2 u x (u x v) with u the vector part.
inline Eigen::Vector3f rotate(const Quaternion& q, const Eigen::Vector3f& v) {
    const float tx = 2 * (q.y * v.z() - q.z * v.y()), ty = 2 * (q.z * v.x() - q.x * v.z()),
                tz = 2 * (q.x * v.y() - q.y * v.x());
    return {v.x() + q.w * tx + (q.y * tz - q.z * ty), v.y() + q.w * ty + (q.z * tx - q.x * tz),
            v.z() + q.w * tz + (q.x * ty - q.y * tx)};
}
}  // namespace

void RotationFkPlan::run(const float* frame, Vec3* out) {
    const float* quats = frame + kRotationFrameHeader;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        const Node& n = nodes_[i];
        const float* q = quats + 4 * n.source;
        const Quaternion local{q[0], q[1], q[2], q[3]};
        if (n.parent < 0) {
            rot_[i] = local;
            pos_[i] = Eigen::Vector3f(frame[0], frame[1], frame[2]);  // the root position is absolute
            continue;
        }
        const Quaternion& parent = rot_[n.parent];
        rot_[i] = parent * local;
        // ASF: the bone vector is fixed in the bone's own rotated frame; BVH: the offset is in the
        // parent's.
        pos_[i] = pos_[n.parent] + rotate(n.bone_end ? rot_[i] : parent, n.offset);
    }
    output_.write(pos_.data(), out);
}

}  // namespace kinedex
