#include "kinedex/core/offline/segment_pattern_search.hpp"

#include <algorithm>
#include <string>
#include <tuple>

#include "kinedex/core/offline/segmentation.hpp"
#include "kinedex/core/runtime/error.hpp"

namespace kinedex {

Query query_of(const SegmentPattern& p, double fps) {
    Query q;
    q.set = p.set;
    q.mode = p.mode;
    for (std::size_t k = 0; k < p.values.size(); ++k) {
        QueryElement e;
        for (FeatureCode v : element_vectors(p, k)) {
            const QueryElement one = element_from_mask(p.set, p.mask, v);
            e.allowed.insert(e.allowed.end(), one.allowed.begin(), one.allowed.end());
        }
        std::sort(e.allowed.begin(), e.allowed.end());
        q.elements.push_back(std::move(e));
    }
    if (p.mode == QueryMode::adaptive) {
        const SegmentTiming t = timing_at(p, fps);
        q.lead_frames = t.lead;
        q.tail_frames = t.tail;
    }
    return q;
}

SegmentPattern segment_pattern_from_example(std::span<const FrameCodes> clip, double fps, FeatureSet set,
                                            FeatureCode mask, QueryMode mode, double slack) {
    SegmentPattern p;
    p.set = set;
    p.mode = mode;
    p.mask = static_cast<FeatureCode>(mask & full_mask(set));
    const SegmentSequence segs = segment(clip, set, p.mask);
    for (const Segment& s : segs) p.values.push_back(s.code);
    if (mode == QueryMode::adaptive && !segs.empty()) {
        p.lead_s = 2.0 * segs.front().length / fps;
        p.tail_s = 2.0 * segs.back().length / fps;
    }
    if (slack > 0 && segs.size() > 1) {
        // The example's own hit starts at its first frame and fires at its last segment.
        const double duration = segs.back().start / fps;
        p.min_s = duration / slack;
        p.max_s = duration * slack;
    }
    check_segment_pattern(p);
    return p;
}

Query query_from_example(std::span<const FrameCodes> clip, FeatureSet set, FeatureCode mask, QueryMode mode) {
    if (mode == QueryMode::exact && (mask & full_mask(set)) != full_mask(set))
        throw Error("exact queries use every feature of the set; use fuzzy or adaptive for a subset");
    // At one frame a second the pattern's times are its frame counts.
    return query_of(segment_pattern_from_example(clip, 1.0, set, mask, mode, 0), 1.0);
}

std::vector<Hit> search_segment_pattern(const Index& index, const SegmentPattern& p, bool scan) {
    check_segment_pattern(p);
    const SetIndex& set = index.sets[static_cast<int>(p.set)];
    if (!set.present) throw Error("the index has no " + std::string(kSetNames[static_cast<int>(p.set)]) + " set");
    // Lead and tail are in frames, so motions at different rates are asked separately.
    std::vector<double> rates;
    for (const IndexedMotion& m : index.motions)
        if (std::find(rates.begin(), rates.end(), m.fps) == rates.end()) rates.push_back(m.fps);
    std::vector<Hit> candidates, found;
    for (double fps : rates) {
        const Query q = query_of(p, fps);
        std::vector<Hit> hits = scan ? scan_query(set, q) : run_query(set, q);
        for (const Hit& h : hits)
            if (index.motions[h.motion].fps == fps) candidates.push_back(h);
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Hit& a, const Hit& b) { return std::tie(a.motion, a.fire) < std::tie(b.motion, b.fire); });
    SegmentFiringRule rule;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
        const Hit& h = candidates[i];
        if (i == 0 || h.motion != candidates[i - 1].motion)
            rule = {timing_at(p, index.motions[h.motion].fps)};  // each motion is a stream of its own
        if (rule.fires(h.start, h.fire)) found.push_back(h);
    }
    return found;
}

}  // namespace kinedex
