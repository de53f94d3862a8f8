// A user's own joint table for a rig nothing can guess (`--map MAP.json`): a JSON object
// from standard joint names to the rig's joint names, {"root": "pelvis", "lknee": "calf_l"}.
// The joints it names are taken as given; map_rig finds the others as usual.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

struct JointMap {
    std::string path;                                 // for messages
    std::vector<std::pair<int, std::string>> joints;  // standard joint, rig joint name
};

// Throws InputError naming the file and the key: not JSON, not an object, a key that is not
// a standard joint, a value that is not a string.
JointMap read_joint_map(const std::string& path);
JointMap parse_joint_map(const std::string& path, const std::string& text);

// Records the map in the skeleton (Skeleton::assigned), so that every mapping of this
// motion follows it. Throws InputError naming a rig joint the skeleton does not have.
void assign_joints(Skeleton& skeleton, const JointMap& map, const std::string& motion_path);

}  // namespace kinedex
