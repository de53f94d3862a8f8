#include "kinedex/core/offline/joint_map.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/json_fields.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/core/runtime/joints.hpp"

namespace kinedex {

JointMap parse_joint_map(const std::string& path, const std::string& text) {
    const nlohmann::json j = parse_json_file(path, text);
    if (!j.is_object()) fail_in_file(path, "a joint map is a JSON object: {\"standard joint\": \"rig joint\", ...}");
    JointMap map{path, {}};
    for (const auto& [key, value] : j.items()) {
        int joint = -1;
        for (std::size_t k = 0; k < kJointCount; ++k)
            if (kJointNames[k] == key) joint = static_cast<int>(k);
        if (joint < 0) {
            std::string names;
            for (auto n : kJointNames) names += (names.empty() ? "" : ", ") + std::string(n);
            fail_in_file(path, fmt::format("'{}' is not a standard joint ({})", key, names));
        }
        if (!value.is_string()) fail_in_file(path, fmt::format("'{}': the rig joint's name, a string", key));
        map.joints.emplace_back(joint, value.get<std::string>());
    }
    return map;
}

JointMap read_joint_map(const std::string& path) {
    return parse_joint_map(path, read_file(path));
}

void assign_joints(Skeleton& skeleton, const JointMap& map, const std::string& motion_path) {
    skeleton.assigned.clear();
    for (const auto& [joint, name] : map.joints) {
        const int node = skeleton.find(name);
        if (node < 0)
            fail_in_file(map.path, fmt::format("'{}': {} has no joint '{}'",
                                               kJointNames[static_cast<std::size_t>(joint)], motion_path, name));
        skeleton.assigned.emplace_back(joint, node);
    }
}

}  // namespace kinedex
