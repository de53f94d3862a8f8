// Pattern files: documented, versioned JSON (docs/patterns.md), either kind.
#pragma once
#include <string>

#include "core/runtime/pattern.hpp"

namespace kinedex {

std::string pattern_to_json(const Pattern& p);
// Throws InputError naming `path` (and the field) for a file that is not a valid pattern.
Pattern pattern_from_json(const std::string& path, const std::string& text);

}  // namespace kinedex
