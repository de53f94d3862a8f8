// The JSON fields of a segment pattern in a pattern file (docs/patterns.md); core's own,
// used by pattern.cpp's reader and writer.
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "kinedex/core/runtime/segment_pattern.hpp"

namespace kinedex {

void write_segment_fields(const SegmentPattern& p, nlohmann::json& j);
// Throws InputError naming the file (and the element) for a field out of place.
SegmentPattern read_segment_fields(const std::string& path, const nlohmann::json& j);

}  // namespace kinedex
