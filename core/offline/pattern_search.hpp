// Motion templates offline: a motion's feature codes decimated to the template rate, and
// a template's hits in a motion, decided by the live firing rule (core/runtime/mt_matcher.hpp).
#pragma once
#include <span>
#include <vector>

#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/gated_template.hpp"
#include "kinedex/core/runtime/mt_matcher.hpp"

namespace kinedex {

// Every k-th frame's code (decimation_for), starting at frame 0.
std::vector<PatternCode> decimate(std::span<const PatternCode> frames, int k);
std::vector<PatternCode> decimate(std::span<const FrameCodes> frames, int k);  // in the 31-feature set
// Per-frame codes of the 31-feature set.
std::vector<PatternCode> relational_codes(std::span<const FrameCodes> frames);
// The 51's codes of frames whose 39 and twelve direction features are given (same length).
std::vector<PatternCode> directional_codes(std::span<const TemplateCode> templates,
                                           std::span<const DirectionCode> directions);
// Every frame's code in a feature set, computed from joint positions.
std::vector<PatternCode> pattern_codes(PatternFeatures set, const Poses& poses, const BodyUnits& units);

// Hits in one motion's features, decided causally: a hit fires at the first column whose
// distance is within the threshold; further hits must start after the previous fire.
// `frames`: every frame's code in the template's feature set. Exhaustive: the DTW runs
// wherever a match can begin; with keyframes only where the template's keyframe chain is
// alive (core/runtime/keyframe_gate.hpp). Either as the live bank under the same gating.
std::vector<PatternHit> search_pattern(const MotionTemplate& t, std::span<const PatternCode> frames, double fps,
                                       TemplateGating gating = TemplateGating::exhaustive);

// A motion's columns [begin, end) (every k-th frame's code, `decimate`).
struct ColumnRange {
    std::int64_t begin = 0, end = 0;
};
// Hits over a motion's columns (frame c·k for column c), visiting only the columns where
// the gate can open, `openings` (sorted, disjoint: for a gate with keyframes, at least every
// column matching its first one; otherwise every column), and those it stays open over.
// The template is reset first, so one serves motion after motion.
std::vector<PatternHit> search_columns(GatedTemplate& t, std::span<const PatternCode> columns, int k,
                                       std::span<const ColumnRange> openings);
// The columns matching a keyframe, as sorted disjoint ranges (a scan; core/offline/
// keyframe_search.hpp finds them from an index's lists).
std::vector<ColumnRange> matching_columns(const Keyframe& key, std::span<const PatternCode> columns);
// Where search_columns must look, by a scan: every column for a gate without keyframes,
// else the columns matching the first keyframe.
std::vector<ColumnRange> openings_for(const KeyframeGate& gate, std::span<const PatternCode> columns);
// The smallest MT distance anywhere in the motion (for thresholds and ranking).
float min_distance(const MotionTemplate& t, const std::vector<PatternCode>& columns);

}  // namespace kinedex
