// Segment patterns: a gesture as a short sequence of F-segments in one index set (spec
// §7), the stored form of a query by example. Search answers them from the index's lists
// (core/offline/segment_pattern_search.hpp); live, they advance only on segment events
// (core/runtime/segment_pattern_bank.hpp). Both apply one firing rule, so a live trigger
// is exactly an offline hit's fire frame.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "kinedex/core/runtime/feature_names.hpp"
#include "kinedex/core/runtime/query_mode.hpp"

namespace kinedex {

struct SegmentPattern {
    FeatureSet set = FeatureSet::lower;
    // exact: one segment of the set per element; fuzzy: one segment per element, looking at
    // the mask's features only; adaptive: each element absorbs a run of segments (spec §7.3).
    QueryMode mode = QueryMode::adaptive;
    FeatureCode mask = 0;             // the features looked at
    std::vector<FeatureCode> values;  // per element its masked feature vector
    // Fuzzy elements (spec §7.2): per element the further masked vectors it allows (sorted,
    // values[k] not among them), as examples that disagree show them; empty: none anywhere.
    std::vector<std::vector<FeatureCode>> alternatives;
    // Adaptive: a hit reaches at most this far into its first and last runs (0: the whole
    // run), as query_from_example sets them (twice the example's first and last segment).
    double lead_s = 0, tail_s = 0;
    // Bounds on a hit's duration from its start to its fire frame (max 0: no upper bound).
    double min_s = 0, max_s = 0;
    // A further fire of the pattern comes at least this long after the previous one.
    double refractory_s = 0;
};

// Whether element k allows the masked vector v (values[k] or one of its alternatives).
bool element_allows(const SegmentPattern& p, std::size_t k, FeatureCode v);
// The masked vectors element k allows, values[k] first.
std::vector<FeatureCode> element_vectors(const SegmentPattern& p, std::size_t k);
// Whether any element allows more than one vector.
inline bool has_alternatives(const SegmentPattern& p) {
    return std::any_of(p.alternatives.begin(), p.alternatives.end(), [](const auto& a) { return !a.empty(); });
}

// A segment pattern's times in frames at a motion's rate.
struct SegmentTiming {
    std::int32_t lead = 0, tail = 0, min = 0, max = 0, refractory = 0;
};
SegmentTiming timing_at(const SegmentPattern& p, double fps);

// Throws Error (with a reason) for a pattern no query could answer: no
// element, a value outside its mask or set, alternatives for an exact pattern or not one
// list per element, or adaptive neighbours that share a vector (not admissible, §7.3).
void check_segment_pattern(const SegmentPattern& p);

// The firing rule, shared by search and the live matcher. Candidates come in fire order
// (one at most per fire frame); a candidate fires when its duration is within the bounds,
// it starts after the previous fire, and the refractory time has passed.
struct SegmentFiringRule {
    SegmentTiming timing;
    std::int64_t last_fire = -1;
    bool fires(std::int64_t start, std::int64_t fire) {
        const std::int64_t duration = fire - start;
        if (duration < timing.min || (timing.max > 0 && duration > timing.max)) return false;
        if (last_fire >= 0 && (start <= last_fire || fire - last_fire < timing.refractory)) return false;
        last_fire = fire;
        return true;
    }
};

}  // namespace kinedex
