#include "kinedex/core/offline/keyframe_search.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>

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

std::vector<PatternCode> relational_columns(const Index& index, std::uint32_t motion, int k) {
    const auto frames = static_cast<std::int64_t>(index.motions.at(motion).frames);
    std::vector<PatternCode> out(static_cast<std::size_t>(columns_from(frames, k)), 0);
    int offset = 0;
    for (int s = 0; s < kSetCount; ++s) {
        if (!index.sets[s].present) throw std::invalid_argument("the index lacks a feature set (index all three)");
        for (const Segment& seg : index.sets[s].segments[motion])
            for (std::int64_t c = columns_from(seg.start, k); c < columns_from(seg.start + seg.length, k); ++c)
                out[static_cast<std::size_t>(c)] |= static_cast<PatternCode>(seg.code) << offset;
        offset += kSetSize[s];
    }
    return out;
}

}  // namespace kinedex
