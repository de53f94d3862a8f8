// BVH (Biovision hierarchy) motions: any channel order per joint, translation channels on
// any joint, End Sites, any indentation and line ends, `Frames:` checked against the data.
#pragma once
#include <string>
#include <string_view>

#include "core/skeleton.hpp"

namespace kinedex {

Motion read_bvh(const std::string& path);
Motion parse_bvh(const std::string& path, std::string_view text);

// Writes a motion as BVH (nodes must be BVH-style: origin offsets, not ASF bone ends).
std::string format_bvh(const Motion& motion);

}  // namespace kinedex
