// Segment patterns: a gesture as a short sequence of F-segments in one index set (spec
// §7), the stored form of a query by example. Search answers them from the index's lists;
// live, they advance only on segment events (core/segment_pattern_bank.hpp). Both apply
// one firing rule, so a live trigger is exactly an offline hit's fire frame.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/feature_names.hpp"
#include "core/query.hpp"

namespace kinedex {

struct SegmentPattern {
    FeatureSet set = FeatureSet::lower;
    // exact: one segment of the set per element; fuzzy: one segment per element, looking at
    // the mask's features only; adaptive: each element absorbs a run of segments (spec §7.3).
    QueryMode mode = QueryMode::adaptive;
    FeatureCode mask = 0;             // the features looked at
    std::vector<FeatureCode> values;  // per element its masked feature vector
    // Adaptive: a hit reaches at most this far into its first and last runs (0: the whole
    // run), as query_from_example sets them (twice the example's first and last segment).
    double lead_s = 0, tail_s = 0;
    // Bounds on a hit's duration from its start to its fire frame (max 0: no upper bound).
    double min_s = 0, max_s = 0;
    // A further fire of the pattern comes at least this long after the previous one.
    double refractory_s = 0;
};

// A segment pattern's times in frames at a motion's rate.
struct SegmentTiming {
    std::int32_t lead = 0, tail = 0, min = 0, max = 0, refractory = 0;
};
SegmentTiming timing_at(const SegmentPattern& p, double fps);

// The pattern as a query on its set, at a motion's rate (lead and tail in frames).
Query query_of(const SegmentPattern& p, double fps);

// Throws std::invalid_argument (with a reason) for a pattern no query could answer: no
// element, a value outside its mask or set, or adaptive elements that do not change.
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

// A pattern learned from one example clip: its segments in `set` looking at `mask` only
// (admissible by construction), the duration bounds the example's start-to-fire time
// divided and multiplied by `slack` (0: no bounds).
SegmentPattern segment_pattern_from_example(std::span<const FrameCodes> clip, double fps, FeatureSet set,
                                            FeatureCode mask, QueryMode mode, double slack);

// A query by example: the clip's segments looking at the features in `mask` only (spec
// §7.3: admissible by construction), lead and tail in frames. Exact mode needs the whole
// set in the mask.
Query query_from_example(std::span<const FrameCodes> clip, FeatureSet set, FeatureCode mask, QueryMode mode);

// A pattern learned from examples of one action (and optionally negatives: clips of other
// actions): features of `mask` whose segments the examples share. Each example's segments
// over the candidate features are tried as the pattern, and the one that finds the most
// examples and the fewest negatives is kept; while that leaves examples unfound, the
// feature (or, when no single one helps, the pair of features) whose removal finds more of
// them goes: a performer's own way of moving shows in the features the examples disagree
// on. A pattern has two elements at least (one fires wherever its vector begins) unless an
// example has a single segment. Duration bounds span every example's, with the slack.
struct SegmentLearning {
    int examples_found = 0, negatives_found = 0;  // durations aside
    // The better pattern: more examples found less negatives found, then more examples.
    bool beats(const SegmentLearning& o) const {
        const int score = examples_found - negatives_found, other = o.examples_found - o.negatives_found;
        return score != other ? score > other : examples_found > o.examples_found;
    }
};
SegmentPattern learn_segment_pattern(const std::vector<std::vector<FrameCodes>>& examples,
                                     const std::vector<std::vector<FrameCodes>>& negatives, double fps, FeatureSet set,
                                     FeatureCode mask, QueryMode mode, double slack, SegmentLearning& learning);

// Which of the clips (every frame's features, at one rate) the pattern fires in.
std::vector<bool> clips_hit(const SegmentPattern& p, const std::vector<std::vector<FrameCodes>>& clips, double fps);

// Every hit of the pattern in an index, found in its set's lists (run_query at each
// motion's rate; scan: by scan_query, the brute-force reference), the firing rule applied
// per motion in fire order. Sorted by (motion, fire).
std::vector<Hit> search_segment_pattern(const Index& index, const SegmentPattern& p, bool scan = false);

// Left and right exchanged (the set's symmetric feature pairs swapped in mask and values).
SegmentPattern mirrored(const SegmentPattern& p);

}  // namespace kinedex
