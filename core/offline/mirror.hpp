// Left and right exchanged: a code, a segment pattern, a pattern (`search --mirror`).
#pragma once
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

// Left/right mirror of a code (the set's symmetric feature pairs swapped).
PatternCode mirror_code(PatternFeatures set, PatternCode code);
// The set's symmetric feature pairs swapped in mask and values.
SegmentPattern mirrored(const SegmentPattern& p);
Pattern mirrored(const Pattern& p);

}  // namespace kinedex
