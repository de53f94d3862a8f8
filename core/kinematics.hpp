// Forward kinematics: channel values to global joint positions, and the standard-joint
// pose sequence that every feature reads.
#pragma once
#include <string>
#include <vector>

#include "core/rig_map.hpp"
#include "core/skeleton.hpp"
#include "core/vec3.hpp"

namespace kinedex {

enum class UpAxis { y, z, automatic };

// The 24 standard joint positions per frame, Y up.
struct Poses {
    double fps = 120.0;
    int frames = 0;
    std::vector<Vec3> joints;  // frames * kJointCount
    const Vec3* frame(int f) const { return joints.data() + static_cast<std::size_t>(f) * kJointCount; }
    Vec3* frame(int f) { return joints.data() + static_cast<std::size_t>(f) * kJointCount; }
};

// Global positions of every node for one frame of channel values (nullptr: rest pose).
void node_positions(const Skeleton& sk, const float* channels, std::vector<Eigen::Vector3d>& out);

// Reusable scratch for pose_frame: allocate once, then no allocation per frame.
struct FkScratch {
    std::vector<Eigen::Matrix3d> rotation;
    std::vector<Eigen::Vector3d> position;
};

// Standard joints of one frame. `z_up` rotates a Z-up rig to Y-up.
void pose_frame(const Skeleton& sk, const RigMap& map, const float* channels, bool z_up,
                FkScratch& scratch, Vec3* out);

// Detects a Z-up rig from the rest pose and the first frame: the body's long axis
// (ankles to head) lies along Z.
bool detect_z_up(const Skeleton& sk, const RigMap& map, const float* first_frame);

Poses compute_poses(const Motion& m, const RigMap& map, UpAxis up = UpAxis::automatic);

}  // namespace kinedex
