#include "kinedex/core/runtime/rotation_fk.hpp"

#include <cassert>
#include <cstring>

#include "kinedex/core/runtime/kinematics.hpp"

namespace kinedex {

namespace {
// Quaternions composed and applied directly: fewer operations per joint than rotation
// matrices, and no normalization, which the frame's producer owes (unit quaternions). A
// quaternion is one vector (w, x, y, z), a point (0, x, y, z), so each product is four
// multiplies of shuffled copies (vector extensions: SSE here, NEON elsewhere).
using F = FloatLanes;

// v's lanes in the order A, B, C, D (GCC and Clang spell the shuffle differently; both
// compile it to one shufps).
template <int A, int B, int C, int D>
inline F shuffle(const F& v) {
#if defined(__clang__)
    return __builtin_shufflevector(v, v, A, B, C, D);
#else
    return __builtin_shuffle(v, IntLanes{A, B, C, D});
#endif
}

template <int Lane>
inline F splat(const F& v) {
    return shuffle<Lane, Lane, Lane, Lane>(v);
}

// Hamilton product a b.
inline F multiply(const F& a, const F& b) {
    return splat<0>(a) * b + splat<1>(a) * shuffle<1, 0, 3, 2>(b) * F{-1, 1, -1, 1} +
           splat<2>(a) * shuffle<2, 3, 0, 1>(b) * F{-1, 1, 1, -1} +
           splat<3>(a) * shuffle<3, 2, 1, 0>(b) * F{-1, -1, 1, 1};
}

// The cross product of the vector parts (lane 0 stays 0 when b's is 0).
inline F cross(const F& a, const F& b) {
    return shuffle<0, 2, 3, 1>(a) * shuffle<0, 3, 1, 2>(b) - shuffle<0, 3, 1, 2>(a) * shuffle<0, 2, 3, 1>(b);
}

// q v q*, as v + w t + u x t with t = 2 u x v, u the vector part.
inline F rotate(const F& q, const F& v) {
    const F t = cross(q, v) * 2.0f;
    return v + splat<0>(q) * t + cross(q, t);
}
}  // namespace

RotationFkPlan::RotationFkPlan(const Skeleton& sk, const RigMap& map, bool z_up)
    : frame_size_(rotation_frame_size(sk)) {
    for_each_kept(sk, output_.keep(sk, map, z_up), [&](std::size_t i, int parent) {
        const SkeletonNode& sn = sk.nodes[i];
        const Eigen::Vector3f o = sn.offset.cast<float>();
        nodes_.push_back({parent, static_cast<int>(i), sn.bone_end, F{0, o.x(), o.y(), o.z()}});
    });
}

RotationFkPlan::Context::Context(const RotationFkPlan& plan)
    : rot_(plan.nodes_.size()), pos_(plan.nodes_.size()), xyz_(3 * plan.nodes_.size()) {}

void RotationFkPlan::run(std::span<const float> frame, std::span<Vec3> out, Context& context) const {
    assert(context.rot_.size() == nodes_.size() && context.xyz_.size() == 3 * nodes_.size());
    assert(frame.size() >= static_cast<std::size_t>(frame_size_));
    assert(out.size() >= static_cast<std::size_t>(kJointCount));
    std::vector<FloatLanes>& rot = context.rot_;
    std::vector<FloatLanes>& pos = context.pos_;
    const float* quats = frame.data() + kRotationFrameHeader;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        const Node& n = nodes_[i];
        const float* q = quats + 4 * n.source;
        const F local{q[0], q[1], q[2], q[3]};
        if (n.parent < 0) {
            rot[i] = local;
            pos[i] = F{0, frame[0], frame[1], frame[2]};  // the root position is absolute
        } else {
            const F parent = rot[n.parent];
            rot[i] = multiply(parent, local);
            // ASF: the bone vector is fixed in the bone's own rotated frame; BVH: the offset
            // is in the parent's.
            pos[i] = pos[n.parent] + rotate(n.bone_end ? rot[i] : parent, n.offset);
        }
        for (int a = 0; a < 3; ++a) context.xyz_[3 * i + a] = pos[i][a + 1];
    }
    output_.write_lane(context.xyz_.data(), 1, 0, out.data());
}

}  // namespace kinedex
