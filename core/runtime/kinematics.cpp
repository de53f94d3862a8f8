#include "kinedex/core/runtime/kinematics.hpp"

#include <algorithm>
#include <cassert>

#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/rotation.hpp"
#include "kinedex/core/runtime/sincos.hpp"

namespace kinedex {
namespace {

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

void JointOutput::write_lane(const float* pos, int lanes, int lane, Vec3* out) const {
    auto at = [&](int slot_index, int axis) { return pos[(slot_index * 3 + axis) * lanes + lane]; };
    // Z-up to Y-up: a rotation of -90 degrees about X, (x, y, z) -> (x, z, -y).
    auto to_vec = [this](float x, float y, float z) { return z_up ? Vec3{x, z, -y} : Vec3{x, y, z}; };
    for (std::size_t j = 0; j < kJointCount; ++j) out[j] = to_vec(at(slot[j], 0), at(slot[j], 1), at(slot[j], 2));
    if (headtop_extrapolation > 0) {
        float t[3];
        for (int a = 0; a < 3; ++a) t[a] = at(head, a) + (at(head, a) - at(neck, a)) * headtop_extrapolation;
        out[headtop] = to_vec(t[0], t[1], t[2]);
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
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) {
                n.axis[r * 3 + k] = static_cast<float>(d(r, k));
                n.axis_t[r * 3 + k] = static_cast<float>(cp(k, r));  // parent's C^T, for translations in its frame
            }
        // The root's offset stays in world axes: it places the root, it is not a bone.
        const Eigen::Vector3d offset =
            sn.bone_end && sn.parent >= 0 ? Eigen::Vector3d(c.transpose() * sn.offset) : sn.offset;
        for (int a = 0; a < 3; ++a) n.offset[a] = static_cast<float>(offset[a]);
        n.translation = sn.translation;
        for (const auto& r : sn.rotation)
            if (n.rotations < 4) n.rotation[n.rotations++] = r;
        nodes_.push_back(n);
    });
}

namespace {
// run_lanes: a sine and cosine per channel, then 9 rotation and 3 position values per node.
std::size_t block_values(int channels, std::size_t nodes) {
    return 2 * static_cast<std::size_t>(channels) + 12 * nodes;
}
// run_one: sines and cosines (rounded up to whole vectors), then the flat positions.
std::size_t trig_values(int channels, std::size_t nodes) {
    const std::size_t padded = (static_cast<std::size_t>(channels) + kFkLanes - 1) / kFkLanes * kFkLanes;
    return 2 * padded + 3 * nodes;
}
}  // namespace

FkPlan::Context::Context(const FkPlan& plan)
    : block_(block_values(plan.channel_count_, plan.nodes_.size())),
      trig_(trig_values(plan.channel_count_, plan.nodes_.size())),
      columns_(4 * plan.nodes_.size()) {}

bool FkPlan::fits(const Context& c) const {
    return c.block_.size() == block_values(channel_count_, nodes_.size()) &&
           c.trig_.size() == trig_values(channel_count_, nodes_.size()) && c.columns_.size() == 4 * nodes_.size();
}

// One frame per lane (kFkLanes frames). frames[l] == nullptr: the rest
// pose in that lane. run_one performs the same operations on one frame, element by element.
void FkPlan::run_lanes(const float* const* frames, Vec3* const* out, Context& context) const {
    using F = FloatLanes;
    constexpr int W = kFkLanes;
    F* scratch = context.block_.data();
    const int nc = channel_count_;
    F* sn = scratch;
    F* cs = sn + nc;
    F* rot = cs + nc;                  // [node][9]
    F* pos = rot + nodes_.size() * 9;  // [node][3]
    const F zero{};
    for (int ch = 0; ch < nc; ++ch) {
        F x = zero;
        for (int l = 0; l < W; ++l) x[l] = frames[l] ? frames[l][ch] : 0.0f;
        sincos_float(x, sn[ch], cs[ch]);
    }
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        const Node& n = nodes_[i];
        F* m = rot + i * 9;
        if (n.parent < 0) {
            for (int e = 0; e < 9; ++e) m[e] = zero + ((e % 4 == 0) ? 1.0f : 0.0f);
        } else {
            const F* pm = rot + static_cast<std::size_t>(n.parent) * 9;
            if (n.has_axis) {  // m = parent * axis
                for (int r = 0; r < 3; ++r)
                    for (int k = 0; k < 3; ++k)
                        m[r * 3 + k] =
                            pm[r * 3] * n.axis[k] + pm[r * 3 + 1] * n.axis[3 + k] + pm[r * 3 + 2] * n.axis[6 + k];
            } else {
                for (int e = 0; e < 9; ++e) m[e] = pm[e];
            }
        }
        // m = m * R(axis, angle) for each rotation channel: two columns mix.
        for (int k = 0; k < n.rotations; ++k) {
            const Axis ax = n.rotation[k].axis;
            const int ci = ax == Axis::x ? 1 : ax == Axis::y ? 2 : 0;
            const int cj = ax == Axis::x ? 2 : ax == Axis::y ? 0 : 1;
            const F s = sn[n.rotation[k].channel], c = cs[n.rotation[k].channel];
            for (int r = 0; r < 3; ++r) {
                const F a = m[r * 3 + ci], b = m[r * 3 + cj];
                m[r * 3 + ci] = a * c + b * s;
                m[r * 3 + cj] = b * c - a * s;
            }
        }
        F* p = pos + i * 3;
        // The point's vector t: the offset, or where the frame has a translation channel its
        // value (the root of an ASF adds it to its offset); an ASF bone's vector is its
        // offset alone. The rest pose keeps the offsets.
        F t[3] = {zero, zero, zero};
        for (int a = 0; a < 3; ++a) {
            const int tc = n.bone_end && n.parent >= 0 ? -1 : n.translation[a];
            const float base = n.bone_end ? n.offset[a] : 0.0f;
            for (int l = 0; l < W; ++l) t[a][l] = tc >= 0 && frames[l] ? base + frames[l][tc] : n.offset[a];
        }
        if (n.parent < 0) {
            for (int a = 0; a < 3; ++a) p[a] = t[a];
            continue;
        }
        const F* pp = pos + static_cast<std::size_t>(n.parent) * 3;
        if (n.bone_end) {  // the bone vector, fixed in the bone's own rotated frame
            for (int r = 0; r < 3; ++r) p[r] = pp[r] + (m[r * 3] * t[0] + m[r * 3 + 1] * t[1] + m[r * 3 + 2] * t[2]);
        } else {  // a translation in the parent's frame: parent rotation times C_parent^T t
            const F* pm = rot + static_cast<std::size_t>(n.parent) * 9;
            F u[3];
            for (int r = 0; r < 3; ++r)
                u[r] = n.axis_t[r * 3] * t[0] + n.axis_t[r * 3 + 1] * t[1] + n.axis_t[r * 3 + 2] * t[2];
            for (int r = 0; r < 3; ++r) p[r] = pp[r] + (pm[r * 3] * u[0] + pm[r * 3 + 1] * u[1] + pm[r * 3 + 2] * u[2]);
        }
    }
    for (int l = 0; l < W; ++l)
        if (out[l]) output_.write_lane(reinterpret_cast<const float*>(pos), W, l, out[l]);
}

// One frame, vectorized within it: a rotation's three columns and a position are each one
// FloatLanes (x, y, z, 0), and sines go four channels at a time. Every element is computed
// by the same operations in the same order as its lane in run_lanes, so both paths agree
// bit for bit (tested); this one is several times faster than a scalar frame.
void FkPlan::run_one(const float* channels, Vec3* out, Context& context) const {
    const int nc = channel_count_;
    const bool rest = channels == nullptr || nc == 0;
    const int padded = (nc + kFkLanes - 1) / kFkLanes * kFkLanes;
    float* sn = context.trig_.data();
    float* cs = sn + padded;
    for (int ch = 0; ch < nc; ch += kFkLanes) {
        FloatLanes x{}, s, c;
        for (int l = 0; l < kFkLanes && ch + l < nc; ++l) x[l] = rest ? 0.0f : channels[ch + l];
        sincos_float(x, s, c);
        for (int l = 0; l < kFkLanes; ++l) sn[ch + l] = s[l], cs[ch + l] = c[l];
    }
    FloatLanes* col = context.columns_.data();  // [node][3]: rotation columns
    FloatLanes* pos = col + 3 * nodes_.size();  // [node]: position
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        const Node& n = nodes_[i];
        FloatLanes* m = col + 3 * i;
        if (n.parent < 0) {
            m[0] = FloatLanes{1, 0, 0, 0}, m[1] = FloatLanes{0, 1, 0, 0}, m[2] = FloatLanes{0, 0, 1, 0};
        } else {
            const FloatLanes* pm = col + 3 * static_cast<std::size_t>(n.parent);
            if (n.has_axis) {
                for (int k = 0; k < 3; ++k) m[k] = pm[0] * n.axis[k] + pm[1] * n.axis[3 + k] + pm[2] * n.axis[6 + k];
            } else {
                m[0] = pm[0], m[1] = pm[1], m[2] = pm[2];
            }
        }
        for (int k = 0; k < n.rotations; ++k) {
            const Axis ax = n.rotation[k].axis;
            const int ci = ax == Axis::x ? 1 : ax == Axis::y ? 2 : 0;
            const int cj = ax == Axis::x ? 2 : ax == Axis::y ? 0 : 1;
            const float s = sn[n.rotation[k].channel], c = cs[n.rotation[k].channel];
            const FloatLanes a = m[ci], b = m[cj];
            m[ci] = a * c + b * s;
            m[cj] = b * c - a * s;
        }
        float t[3];
        for (int a = 0; a < 3; ++a) {
            const int tc = n.bone_end && n.parent >= 0 ? -1 : n.translation[a];
            const float base = n.bone_end ? n.offset[a] : 0.0f;
            t[a] = tc >= 0 && !rest ? base + channels[tc] : n.offset[a];
        }
        if (n.parent < 0) {
            pos[i] = FloatLanes{t[0], t[1], t[2], 0};
        } else if (n.bone_end) {
            pos[i] = pos[n.parent] + (m[0] * t[0] + m[1] * t[1] + m[2] * t[2]);
        } else {
            const FloatLanes* pm = col + 3 * static_cast<std::size_t>(n.parent);
            float u[3];
            for (int r = 0; r < 3; ++r)
                u[r] = n.axis_t[r * 3] * t[0] + n.axis_t[r * 3 + 1] * t[1] + n.axis_t[r * 3 + 2] * t[2];
            pos[i] = pos[n.parent] + (pm[0] * u[0] + pm[1] * u[1] + pm[2] * u[2]);
        }
    }
    float* flat = cs + padded;  // [node][axis], as write_lane reads
    for (std::size_t i = 0; i < nodes_.size(); ++i)
        for (int a = 0; a < 3; ++a) flat[3 * i + a] = pos[i][a];
    output_.write_lane(flat, 1, 0, out);
}

void FkPlan::run(std::span<const float> channels, std::span<Vec3> out, Context& context) const {
    assert(fits(context));
    assert(channels.empty() || channels.size() >= static_cast<std::size_t>(channel_count_));
    assert(out.size() >= static_cast<std::size_t>(kJointCount));
    run_one(channels.empty() ? nullptr : channels.data(), out.data(), context);
}

void FkPlan::run_block(std::span<const float> channels, int count, std::span<Vec3> out, Context& context) const {
    assert(count >= 1 && count <= kFkLanes);
    assert(channels.size() >= static_cast<std::size_t>(count) * channel_count_);
    assert(out.size() >= static_cast<std::size_t>(count) * kJointCount);
    const float* frames[kFkLanes] = {};
    Vec3* outs[kFkLanes] = {};
    for (int l = 0; l < count; ++l) {
        frames[l] = channel_count_ > 0 ? channels.data() + static_cast<std::size_t>(l) * channel_count_ : nullptr;
        outs[l] = out.data() + static_cast<std::size_t>(l) * kJointCount;
    }
    run_frames(std::span(frames, static_cast<std::size_t>(count)), std::span(outs, static_cast<std::size_t>(count)),
               context);
}

void FkPlan::run_frames(std::span<const float* const> frames, std::span<Vec3* const> out, Context& context) const {
    assert(fits(context));
    assert(!frames.empty() && frames.size() <= static_cast<std::size_t>(kFkLanes) && out.size() == frames.size());
    const int count = static_cast<int>(frames.size());
    const float* lanes[kFkLanes];
    Vec3* outs[kFkLanes];
    for (int l = 0; l < kFkLanes; ++l) {
        const bool used = l < count;
        // Unused lanes repeat the last frame (computed, not written).
        lanes[l] = channel_count_ > 0 ? frames[used ? l : count - 1] : nullptr;
        outs[l] = used ? out[l] : nullptr;
    }
    run_lanes(lanes, outs, context);
}

}  // namespace kinedex
