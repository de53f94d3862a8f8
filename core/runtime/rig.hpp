// Which node of a skeleton stands for each of the 24 standard joints (spec §2.1), as
// the kinematics plans take it; made by map_rig (core/offline/rig_map.hpp).
#pragma once
#include <array>

#include "kinedex/core/runtime/joints.hpp"

namespace kinedex {

struct RigMap {
    // Node whose point is the standard joint.
    std::array<int, kJointCount> node{};
    // headtop only, for rigs whose head has no end site: the point head + (head - neck) * k.
    float headtop_extrapolation = 0.0f;
};

}  // namespace kinedex
