// A Unity pose (left-handed, Y up, as humanoid_rig.hpp keeps the humanoid bones) as a
// right-handed one in double precision, and a frame's bones placed in the world that way,
// which the MVN and Motive senders turn into their own axes.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/sim/vmc_performer.hpp"

namespace kinedex::sim {

struct PlacedPose {
    Eigen::Vector3d p;
    Eigen::Quaterniond q;  // unit
};

// The X axis mirrored (humanoid_rig.hpp's mirror_x_*), the rotation normalised.
inline PlacedPose right_handed(const UnityPose& u) {
    float p[3] = {u.p[0], u.p[1], u.p[2]};
    float q[4] = {u.q[3], u.q[0], u.q[1], u.q[2]};
    mirror_x_position(p);
    mirror_x_quaternion_wxyz(q);
    return {Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized()};
}

// Each bone of a frame in the world, right-handed: its parent's placement (the root's for
// the hips) composed with its own.
inline std::array<PlacedPose, kHumanoidBoneCount> world_poses(const VmcFramePoses& frame) {
    std::array<PlacedPose, kHumanoidBoneCount> world;
    const PlacedPose root = right_handed(frame.root);
    for (int b = 0; b < kHumanoidBoneCount; ++b) {  // parents come first
        const PlacedPose local = right_handed(frame.bones[b]);
        const int parent = kHumanoidBones[b].parent;
        const PlacedPose& up = parent < 0 ? root : world[parent];
        world[b] = {up.p + up.q * local.p, (up.q * local.q).normalized()};
    }
    return world;
}

}  // namespace kinedex::sim
