// Motion templates offline: a motion's feature codes decimated to the template rate, and
// a template's hits in a motion, decided by the live firing rule (core/runtime/mt_matcher.hpp).
#pragma once
#include <span>
#include <vector>

#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/mt_matcher.hpp"

namespace kinedex {

// Every k-th frame's code (decimation_for), starting at frame 0.
std::vector<PatternCode> decimate(std::span<const PatternCode> frames, int k);
std::vector<PatternCode> decimate(std::span<const FrameCodes> frames, int k);  // in the 31-feature set
// Per-frame codes of the 31-feature set.
std::vector<PatternCode> relational_codes(std::span<const FrameCodes> frames);
// Every frame's code in a feature set, computed from joint positions.
std::vector<PatternCode> pattern_codes(PatternFeatures set, const Poses& poses, const BodyUnits& units);

// Hits in one motion's features, decided causally: a hit fires at the first column whose
// distance is within the threshold; further hits must start after the previous fire.
// `frames`: every frame's code in the template's feature set.
std::vector<PatternHit> search_pattern(const MotionTemplate& t, std::span<const PatternCode> frames, double fps);
// The smallest MT distance anywhere in the motion (for thresholds and ranking).
float min_distance(const MotionTemplate& t, const std::vector<PatternCode>& columns);

}  // namespace kinedex
