// The 24 standard joints of the reference specification (§2.1), 0-based.
#pragma once
#include <array>
#include <cstddef>
#include <string_view>

namespace kinedex {

enum Joint : int {
    root,
    lhip,
    lknee,
    lankle,
    ltoes,
    rhip,
    rknee,
    rankle,
    rtoes,
    belly,
    chest,
    neck,
    head,
    headtop,
    lclavicle,
    lshoulder,
    lelbow,
    lwrist,
    lfingers,
    rclavicle,
    rshoulder,
    relbow,
    rwrist,
    rfingers,
};
inline constexpr std::size_t kJointCount = 24;

inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "root",   "lhip",   "lknee",    "lankle",    "ltoes",     "rhip",    "rknee",     "rankle",
    "rtoes",  "belly",  "chest",    "neck",      "head",      "headtop", "lclavicle", "lshoulder",
    "lelbow", "lwrist", "lfingers", "rclavicle", "rshoulder", "relbow",  "rwrist",    "rfingers"};

}  // namespace kinedex
