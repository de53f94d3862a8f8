// Segment patterns offline: as queries on the index (spec §7.2-7.3), made from an example
// clip, and searched in an index with the firing rule the live bank applies.
#pragma once
#include <span>
#include <vector>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/offline/query.hpp"
#include "kinedex/core/runtime/segment_pattern.hpp"

namespace kinedex {

// The pattern as a query on its set, at a motion's rate (lead and tail in frames).
Query query_of(const SegmentPattern& p, double fps);

// A pattern learned from one example clip: its segments in `set` looking at `mask` only
// (admissible by construction), the duration bounds the example's start-to-fire time
// divided and multiplied by `slack` (0: no bounds).
SegmentPattern segment_pattern_from_example(std::span<const FrameCodes> clip, double fps, FeatureSet set,
                                            FeatureCode mask, QueryMode mode, double slack);

// A query by example: the clip's segments looking at the features in `mask` only (spec
// §7.3: admissible by construction), lead and tail in frames. Exact mode needs the whole
// set in the mask.
Query query_from_example(std::span<const FrameCodes> clip, FeatureSet set, FeatureCode mask, QueryMode mode);

// Every hit of the pattern in an index, found in its set's lists (run_query at each
// motion's rate; scan: by scan_query, the brute-force reference), the firing rule applied
// per motion in fire order. Sorted by (motion, fire).
std::vector<Hit> search_segment_pattern(const Index& index, const SegmentPattern& p, bool scan = false);

}  // namespace kinedex
