// Forward kinematics: channel values to global joint positions, and the standard-joint
// pose sequence that every feature reads.
#pragma once
#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "kinedex/core/runtime/rig.hpp"
#include "kinedex/core/runtime/sincos.hpp"
#include "kinedex/core/runtime/skeleton.hpp"
#include "kinedex/core/runtime/vec3.hpp"

namespace kinedex {

// Global positions of every node for one frame of channel values (nullptr: rest pose).
void node_positions(const Skeleton& sk, const float* channels, std::vector<Eigen::Vector3d>& out);

// What every forward-kinematics plan keeps and skips: the nodes the standard joints need
// (mapped nodes and their ancestors, in skeleton order), and how their positions become
// the standard joints (Z-up turned to Y-up; headtop extrapolated for rigs without one).
struct JointOutput {
    std::array<int, kJointCount> slot{};  // position slot of each standard joint
    int head = 0, neck = 0;
    float headtop_extrapolation = 0;
    bool z_up = false;
    // Slots of the kept nodes per skeleton node (-1: not needed), filling `slot`.
    std::vector<int> keep(const Skeleton& sk, const RigMap& map, bool z_up);
    void write(const Eigen::Vector3f* positions, Vec3* out) const { write_lane(positions->data(), 1, 0, out); }
    // The same from positions laid out [slot][axis][lane] with `lanes` lanes.
    void write_lane(const float* positions, int lanes, int lane, Vec3* out) const;
};

// Calls visit(node, parent's slot or -1) for every kept node (slots as from keep()), in
// skeleton order, so parents come first.
template <class Visit>
void for_each_kept(const Skeleton& sk, const std::vector<int>& slot, Visit&& visit) {
    for (std::size_t i = 0; i < sk.nodes.size(); ++i)
        if (slot[i] >= 0) visit(i, sk.nodes[i].parent < 0 ? -1 : slot[sk.nodes[i].parent]);
}

// Forward kinematics prepared once for a skeleton and its rig map: constant matrices
// precomputed, nodes that no standard joint depends on dropped. The plan is immutable
// once built, so one plan serves every thread; what a run writes lives in a Context that
// the caller owns (one per thread), sized once, so each frame is one call with no
// allocation (ozz-animation's job and context split). Offline, frames go through in
// blocks of kFkLanes, one frame per vector lane (the arithmetic of one frame is a chain
// of small dependent products, too short to vectorize within a frame); live, one frame at
// a time. Both run the same per-lane float operations (no contraction, sincos_float), so
// they give bit-identical positions.
inline constexpr int kFkLanes = sizeof(FloatLanes) / sizeof(float);
class FkPlan {
public:
    // Scratch for runs of one plan: a block's sines, cosines, rotations and positions;
    // one frame's sines, cosines and flat positions, its rotation columns and positions.
    class Context {
    public:
        Context() = default;
        explicit Context(const FkPlan& plan);

    private:
        friend class FkPlan;
        std::vector<FloatLanes> block_;
        std::vector<float> trig_;
        std::vector<FloatLanes> columns_;
    };

    FkPlan() = default;
    FkPlan(const Skeleton& sk, const RigMap& map, bool z_up);
    // Channel values a frame holds.
    int channel_count() const { return channel_count_; }
    // Standard joints of one frame (channels empty: the rest pose) into out[0, kJointCount).
    void run(std::span<const float> channels, std::span<Vec3> out, Context& context) const;
    // Standard joints of `count` (1 to kFkLanes) consecutive frames of channel values.
    void run_block(std::span<const float> channels, int count, std::span<Vec3> out, Context& context) const;
    // The same for frames anywhere (at most kFkLanes, each channel_count() values long):
    // frames[l] to out[l] (kJointCount joints each).
    void run_frames(std::span<const float* const> frames, std::span<Vec3* const> out, Context& context) const;

    struct Node {
        int parent = -1;
        bool bone_end = false, has_axis = false;
        float axis[9];    // C_parent^T C_k, row-major
        float axis_t[9];  // C_parent^T, row-major
        float offset[3];
        std::array<int, 3> translation{-1, -1, -1};
        std::array<RotationChannel, 4> rotation{};
        int rotations = 0;
    };

private:
    void run_lanes(const float* const* frames, Vec3* const* out, Context& context) const;
    void run_one(const float* channels, Vec3* out, Context& context) const;
    bool fits(const Context& context) const;  // sized for this plan

    std::vector<Node> nodes_;
    JointOutput output_;
    int channel_count_ = 0;
};

}  // namespace kinedex
