// Unity's humanoid rig (HumanBodyBones), the skeleton that VMC senders stream: which bones
// the 24 standard joints need, their hierarchy, and the axes (Unity is left-handed, Y up,
// metres; the features see a right-handed pose, so a stream converts once, at its source).
#pragma once
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kinedex/core/runtime/rig.hpp"
#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

// The bones kinedex reads, in an order where parents come first. Other HumanBodyBones
// (fingers but the middle proximal, eyes, jaw) are known but not needed.
enum class HumanoidBone : int {
    hips,
    spine,
    chest,
    upper_chest,
    neck,
    head,
    left_upper_leg,
    left_lower_leg,
    left_foot,
    left_toes,
    right_upper_leg,
    right_lower_leg,
    right_foot,
    right_toes,
    left_shoulder,
    left_upper_arm,
    left_lower_arm,
    left_hand,
    left_middle_proximal,
    right_shoulder,
    right_upper_arm,
    right_lower_arm,
    right_hand,
    right_middle_proximal,
};
inline constexpr int kHumanoidBoneCount = 24;

struct HumanoidBoneInfo {
    std::string_view name;  // as HumanBodyBones spells it
    int parent;             // in Unity's hierarchy; -1 for the hips
    bool required;          // Unity's avatar needs it
};
extern const std::array<HumanoidBoneInfo, kHumanoidBoneCount> kHumanoidBones;

// What a HumanBodyBones name is: one of the bones above, another humanoid bone kinedex does
// not need (-1), or not a HumanBodyBones name at all (nullopt). No allocation.
std::optional<int> humanoid_bone_of(std::string_view name);

// A humanoid stream's skeleton: a BVH-style node per bone present (offsets from the bones'
// local positions, right-handed), end sites where a standard joint has no bone (head top,
// and fingers or toes a rig lacks), and the rig map from the names (no guessing).
struct HumanoidSkeleton {
    Skeleton skeleton;
    RigMap rig;
    // Skeleton node of each bone, -1 when absent.
    std::array<int, kHumanoidBoneCount> node{};
};
// present[b]: bone b was sent; local_position[b]: its local position, already right-handed.
// Throws Error naming the required bones that are missing.
HumanoidSkeleton humanoid_skeleton(const std::array<bool, kHumanoidBoneCount>& present,
                                   const std::array<Eigen::Vector3d, kHumanoidBoneCount>& local_position);

// A bone's pose as Unity has it (and VMC sends it): position in metres, then the rotation
// quaternion's x, y, z, w.
struct UnityPose {
    std::array<float, 3> p{};
    std::array<float, 4> q{0, 0, 0, 1};
};

// Unity (left-handed, Y up) to right-handed Y up and back: the X axis mirrored. A position
// (x, y, z) becomes (-x, y, z); a rotation's quaternion (w, x, y, z) becomes (w, x, -y, -z).
// The mirror is its own inverse, and it keeps the body's left on its left.
inline void mirror_x_position(float* p) {
    p[0] = -p[0];
}
inline void mirror_x_quaternion_wxyz(float* q) {
    q[2] = -q[2];
    q[3] = -q[3];
}

}  // namespace kinedex
