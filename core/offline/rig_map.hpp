// Which node of a skeleton stands for each of the 24 standard joints (spec §2.1).
// ASF skeletons use the CMU/HDM05 bone table (spec §2.2). BVH rigs are mapped by
// structure guided by names, so that one rule covers the exporter families
// (CMU/cgspeed, MotionBuilder/Mixamo, Poser/Daz/Second Life, Unity, Biovision,
// Xsens, OptiTrack, Axis Neuron, MakeHuman, SMPL): find the wrists and ankles by name,
// then walk up the chain to elbow, shoulder, knee and hip. That sidesteps the
// "Shoulder"/"Hip" traps: what a family calls the upper arm is whatever sits above the elbow.
#pragma once
#include <array>
#include <string>

#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/rig.hpp"
#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

// Why each standard joint is the node it is, for `kinedex rig`: the rule that chose it.
struct RigReport {
    std::array<std::string, kJointCount> why;
};

// Throws InputError naming `path`, the missing standard joints and the rig's joint names.
// Joints the user assigned (Skeleton::assigned) are taken as given.
RigMap map_rig(const Skeleton& skeleton, const std::string& path, RigReport* report = nullptr);

// Side and base name of a joint name, e.g. "mixamorig:LeftUpLeg" -> ('L', "upleg").
struct NameParts {
    char side = 0;  // 'L', 'R' or 0
    std::string base;
};
NameParts split_joint_name(const std::string& name);

}  // namespace kinedex
