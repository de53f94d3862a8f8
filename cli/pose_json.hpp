// A pose as the web pages draw it: 24 joints as 72 numbers (x, y, z each, to a thousandth
// of the body's units), and the 31 features as a string of 0 and 1 (feature 0 first).
#pragma once
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/vec3.hpp"

namespace kinedex::cli {

inline nlohmann::json joints_json(const Vec3* joints) {
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t j = 0; j < kJointCount; ++j)
        for (double v : {joints[j].x, joints[j].y, joints[j].z}) out.push_back(std::round(v * 1000.0) / 1000.0);
    return out;
}

inline std::string feature_bits(const FrameCodes& codes) {
    const std::uint32_t all = combined_code(codes);
    std::string bits(31, '0');
    for (int f = 0; f < 31; ++f)
        if (all >> f & 1) bits[static_cast<std::size_t>(f)] = '1';
    return bits;
}

}  // namespace kinedex::cli
