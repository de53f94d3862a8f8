// A motion template's keyframes (spec §7.5 step 1): template columns whose entries in one
// feature group (lower, upper or mixed body) are firmly 0 or 1. A match of the template
// passes near each of them in order, so a stream only needs the template's DTW where its
// keyframe chain is alive (core/runtime/keyframe_gate.hpp), and an index finds those
// places from its lists (core/offline/keyframe_search.hpp).
#pragma once
#include <bit>
#include <vector>

#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

struct Keyframe {
    int row = 0;    // template column
    int group = 0;  // its body region, a FeatureSet (for the 31: the index set whose lists answer it)
    PatternCode care = 0, value = 0;
    int tolerance = 0;  // mismatches among `care` allowed
};

// The rule's parameters (docs/design.md: how they were chosen and what they cost). An
// entry counts when it is stable over three columns (smoothing, spec §7.5); a column's
// score in a group is (2·ones + 1.2·zeros) / group size, tapered by a Hann ramp over the
// first and last `border` of the template; keyframes are the best scores of at least
// `min_score`, at most `max_keyframes`, no two within `min_separation` columns. When none
// reaches `min_score` the best positive score is taken alone.
// A keyframe allows mismatches among its entries: one when it has at least
// `tolerant_from` (the spec's `mismatch = 1`), and at least threshold_share · threshold ·
// entries (a lenient template's matches mismatch more). full_budget: as many as the
// template's threshold allows in one cell, which loses no hit of the exhaustive DTW
// (keyframe_gate.hpp) but prunes little.
struct KeyframeRule {
    float min_score = 0.9f;
    int max_keyframes = 8;
    int min_separation = 5;
    float border = 0.2f;
    int tolerant_from = 4;
    float threshold_share = 2.0f;
    bool full_budget = false;
};

// By template column. Empty when the template has no stable entry at all.
std::vector<Keyframe> choose_keyframes(const MotionTemplate& t, const KeyframeRule& rule = {});

inline bool keyframe_matches(const Keyframe& k, PatternCode code) {
    return std::popcount((code ^ k.value) & k.care) <= k.tolerance;
}

}  // namespace kinedex
