#include "kinedex/core/offline/keyframe_search.hpp"

#include <algorithm>
#include <bit>

namespace kinedex {

namespace {
std::int64_t columns_from(std::int64_t frame, int k) {
    return (frame + k - 1) / k;
}  // the first column at or after
}  // namespace

std::optional<std::vector<std::vector<ColumnRange>>> keyframe_columns(const Index& index, PatternFeatures features,
                                                                      const Keyframe& key) {
    if (features != PatternFeatures::relational31) return std::nullopt;
    const SetIndex& set = index.sets[static_cast<std::size_t>(key.group)];
    if (!set.present) return std::nullopt;
    const int offset = std::countr_zero(region_mask(features, static_cast<FeatureSet>(key.group)));
    std::vector<std::vector<ColumnRange>> out(index.motions.size());
    const auto codes = static_cast<PatternCode>(1) << kSetSize[key.group];
    for (PatternCode c = 0; c < codes; ++c) {
        if (!keyframe_matches(key, c << offset)) continue;
        for (SegmentRef r : set.list(static_cast<FeatureCode>(c))) {
            const std::uint32_t m = ref_motion(r);
            const Segment& seg = set.segment_at(r);
            const int k = decimation_for(index.motions[m].fps);
            const ColumnRange cols{columns_from(seg.start, k), columns_from(seg.start + seg.length, k)};
            if (cols.begin < cols.end) out[m].push_back(cols);
        }
    }
    for (auto& ranges : out) {  // the lists come code by code: sort, then join neighbours
        std::sort(ranges.begin(), ranges.end(),
                  [](const ColumnRange& a, const ColumnRange& b) { return a.begin < b.begin; });
        std::size_t kept = 0;
        for (const ColumnRange& r : ranges)
            if (kept > 0 && ranges[kept - 1].end >= r.begin)
                ranges[kept - 1].end = std::max(ranges[kept - 1].end, r.end);
            else
                ranges[kept++] = r;
        ranges.resize(kept);
    }
    return out;
}

}  // namespace kinedex
