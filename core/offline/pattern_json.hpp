// Pattern files: documented, versioned JSON (docs/patterns.md), either kind.
#pragma once
#include <string>

#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

// The ranges a pattern file's fields are read in: distances and thresholds (an MT distance
// is a few units at the most), times in seconds.
inline constexpr double kMaxPatternDistance = 1000.0;
inline constexpr double kMaxPatternSeconds = 3600.0;

std::string pattern_to_json(const Pattern& p);
// Throws InputError naming `path` (and the field) for a file that is not a valid pattern.
Pattern pattern_from_json(const std::string& path, const std::string& text);

}  // namespace kinedex
