// Queries on the index (spec §7.2, §7.3): exact, fuzzy and adaptive fuzzy hits, and the
// brute-force scan of the segment sequences that every mode is tested against.
#pragma once
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/runtime/hit.hpp"
#include "kinedex/core/runtime/query_mode.hpp"

namespace kinedex {

// One query element: the set of feature vectors it allows (sorted, no duplicates).
struct QueryElement {
    std::vector<FeatureCode> allowed;
    bool allows(FeatureCode c) const;
};
// {v : v & mask == value & mask} over a set's codes: the don't-care form.
QueryElement element_from_mask(FeatureSet set, FeatureCode mask, FeatureCode value);

struct Query {
    FeatureSet set = FeatureSet::lower;
    QueryMode mode = QueryMode::adaptive;
    std::vector<QueryElement> elements;
    // Adaptive: the first and last elements may absorb long runs (a subset of features is
    // often idle before and after the action). A hit reaches at most this many frames into
    // them (0: the whole run); set from twice the example's durations.
    std::int32_t lead_frames = 0, tail_frames = 0;
};

// Hits sorted by (motion, start). Exact and fuzzy: one database segment per element.
// Adaptive: each element absorbs a maximal run of segments it allows; a hit starts where
// a run of the first element starts (spec §7.3, one hit per chain).
std::vector<Hit> run_query(const SetIndex& index, const Query& q);
// The same into a caller-owned vector (cleared first), whose capacity a caller that runs
// many queries reuses: no allocation once it has grown.
void run_query(const SetIndex& index, const Query& q, std::vector<Hit>& hits);
// The reference: the same hits by scanning every segment sequence.
std::vector<Hit> scan_query(const SetIndex& index, const Query& q);
void scan_query(const SetIndex& index, const Query& q, std::vector<Hit>& hits);

// A query by example: query_from_example (core/offline/segment_pattern_search.hpp), the example's
// segment pattern asked of the index.

// Hits of sub-queries on several sets, kept where every set hits the same motion with
// overlapping frames; the result spans their union and fires when the last one fires.
std::vector<Hit> merge_hits(const std::vector<std::vector<Hit>>& per_set);

}  // namespace kinedex
