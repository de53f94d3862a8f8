// A motion's standard-joint poses, computed in one pass (forward kinematics a block of
// frames at a time), and its features over every frame: the offline side of
// core/runtime's kinematics plans and feature trackers, bit for bit the same values.
#pragma once
#include <vector>

#include "kinedex/core/runtime/direction_features.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/kinematics.hpp"
#include "kinedex/core/runtime/template_features.hpp"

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

// Detects a Z-up rig from the rest pose and the first frame: the body's long axis
// (ankles to head) lies along Z.
bool detect_z_up(const Skeleton& sk, const RigMap& map, const float* first_frame);

// Whether to turn a motion Z-up to Y-up: as the option says, or detected (automatic).
bool is_z_up(const Motion& m, const RigMap& map, UpAxis up);

Poses compute_poses(const Motion& m, const RigMap& map, UpAxis up = UpAxis::automatic);

// A per-frame tracker (constructed from body units and a rate, step(joints) per frame)
// run over every frame of a pose sequence.
template <class Tracker>
auto track_poses(const Poses& poses, const BodyUnits& units) {
    Tracker tracker(units, poses.fps);
    std::vector<decltype(tracker.step(poses.frame(0)))> out(static_cast<std::size_t>(poses.frames));
    for (int f = 0; f < poses.frames; ++f) out[static_cast<std::size_t>(f)] = tracker.step(poses.frame(f));
    return out;
}

// Features of every frame of a pose sequence, in one pass.
std::vector<FrameCodes> compute_features(const Poses& poses, const BodyUnits& units);

// The 39 features of every frame (spec §6).
std::vector<TemplateCode> compute_template_features(const Poses& poses, const BodyUnits& units);

// The twelve direction features of every frame (core/runtime/direction_features.hpp).
std::vector<DirectionCode> compute_direction_features(const Poses& poses, const BodyUnits& units);

}  // namespace kinedex
