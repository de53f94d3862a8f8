#include "core/segment_pattern.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

#include "core/index.hpp"
#include "core/pattern.hpp"
#include "core/segmentation.hpp"

namespace kinedex {

namespace {

std::int32_t frames_at(double seconds, double fps) {
    return static_cast<std::int32_t>(std::lround(seconds * fps));
}

// Where a set's bits sit in the combined 31-feature code (lower, upper, mixed).
int set_offset(FeatureSet set) {
    int offset = 0;
    for (int s = 0; s < static_cast<int>(set); ++s) offset += kSetSize[s];
    return offset;
}

FeatureCode mirror_in_set(FeatureSet set, FeatureCode code) {
    const int offset = set_offset(set);
    const PatternCode m = mirror_code(PatternFeatures::relational31, PatternCode{code} << offset) >> offset;
    // The mirror pairs of the 31 lie within one set (left and right foot, hand, ...).
    if (m & ~PatternCode{full_mask(set)}) throw std::logic_error("mirror leaves the feature set");
    return static_cast<FeatureCode>(m);
}

}  // namespace

SegmentTiming timing_at(const SegmentPattern& p, double fps) {
    return {frames_at(p.lead_s, fps), frames_at(p.tail_s, fps), frames_at(p.min_s, fps), frames_at(p.max_s, fps),
            frames_at(p.refractory_s, fps)};
}

void check_segment_pattern(const SegmentPattern& p) {
    const FeatureCode full = full_mask(p.set);
    if (p.values.empty()) throw std::invalid_argument("a segment pattern needs at least one element");
    if (p.mask == 0 || (p.mask & ~full))
        throw std::invalid_argument("the mask names no feature or one outside the set");
    if (p.mode == QueryMode::exact && p.mask != full)
        throw std::invalid_argument("exact patterns look at every feature of the set; use fuzzy or adaptive");
    for (std::size_t k = 0; k < p.values.size(); ++k) {
        if (p.values[k] & ~p.mask)
            throw std::invalid_argument("element " + std::to_string(k) + " sets a feature outside the mask");
        // Adaptive runs are forced only when consecutive elements differ (admissible, §7.3).
        if (p.mode == QueryMode::adaptive && k > 0 && p.values[k] == p.values[k - 1])
            throw std::invalid_argument("adaptive elements " + std::to_string(k - 1) + " and " + std::to_string(k) +
                                        " are equal (not admissible)");
    }
    if (p.lead_s < 0 || p.tail_s < 0 || p.min_s < 0 || p.max_s < 0 || p.refractory_s < 0)
        throw std::invalid_argument("negative time");
    if (p.max_s > 0 && p.max_s < p.min_s) throw std::invalid_argument("duration bounds out of order");
}

Query query_of(const SegmentPattern& p, double fps) {
    Query q;
    q.set = p.set;
    q.mode = p.mode;
    for (FeatureCode v : p.values) q.elements.push_back(element_from_mask(p.set, p.mask, v));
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
        throw std::invalid_argument("exact queries use every feature of the set; use fuzzy or adaptive for a subset");
    // At one frame a second the pattern's times are its frame counts.
    return query_of(segment_pattern_from_example(clip, 1.0, set, mask, mode, 0), 1.0);
}

namespace {

Index index_of(const std::vector<std::vector<FrameCodes>>& clips, double fps) {
    std::vector<MotionFeatures> motions;
    for (const auto& c : clips) {
        MotionFeatures m;
        m.motion = {"clip", static_cast<std::int32_t>(c.size()), fps};
        m.codes = c;
        motions.push_back(std::move(m));
    }
    return build_index(motions);
}

// Which of the clips (motions of `index`) the pattern fires in.
std::vector<bool> hit_in(const Index& index, const SegmentPattern& p) {
    std::vector<bool> hit(index.motions.size(), false);
    if (!index.motions.empty())
        for (const Hit& h : search_segment_pattern(index, p)) hit[h.motion] = true;
    return hit;
}

int found_in(const Index& index, const SegmentPattern& p) {
    const std::vector<bool> hit = hit_in(index, p);
    return static_cast<int>(std::count(hit.begin(), hit.end(), true));
}

struct Candidate {
    SegmentPattern pattern;
    SegmentLearning found{-1, 0};
    bool better_than(const Candidate& o) const { return found.beats(o.found); }
};

class SegmentLearner {
public:
    SegmentLearner(const std::vector<std::vector<FrameCodes>>& examples,
                   const std::vector<std::vector<FrameCodes>>& negatives, double fps, FeatureSet set, QueryMode mode)
        : examples_(examples),
          fps_(fps),
          set_(set),
          mode_(mode),
          positives_(index_of(examples, fps)),
          negatives_(index_of(negatives, fps)) {}

    // The best pattern over exactly these features: each example's segments tried.
    Candidate best_over(FeatureCode mask) const {
        std::vector<SegmentPattern> tried;
        for (const auto& e : examples_) tried.push_back(segment_pattern_from_example(e, fps_, set_, mask, mode_, 0));
        const bool any_long =
            std::any_of(tried.begin(), tried.end(), [](const auto& p) { return p.values.size() > 1; });
        Candidate best;
        for (SegmentPattern& p : tried) {
            if (any_long && p.values.size() < 2) continue;
            Candidate c{std::move(p), {}};
            // Durations aside: the bounds are set from the examples found afterwards.
            c.found = {found_in(positives_, c.pattern), found_in(negatives_, c.pattern)};
            if (best.found.examples_found < 0 || c.better_than(best)) best = std::move(c);
        }
        return best;
    }
    const Index& positives() const { return positives_; }

private:
    const std::vector<std::vector<FrameCodes>>& examples_;
    double fps_;
    FeatureSet set_;
    QueryMode mode_;
    Index positives_, negatives_;
};

}  // namespace

std::vector<bool> clips_hit(const SegmentPattern& p, const std::vector<std::vector<FrameCodes>>& clips, double fps) {
    return hit_in(index_of(clips, fps), p);
}

SegmentPattern learn_segment_pattern(const std::vector<std::vector<FrameCodes>>& examples,
                                     const std::vector<std::vector<FrameCodes>>& negatives, double fps, FeatureSet set,
                                     FeatureCode mask, QueryMode mode, double slack, SegmentLearning& learning) {
    if (examples.empty()) throw std::invalid_argument("no example to learn from");
    const SegmentLearner learner(examples, negatives, fps, set, mode);
    const int n = static_cast<int>(examples.size());
    mask = static_cast<FeatureCode>(mask & full_mask(set));
    Candidate best = learner.best_over(mask);
    // Exact patterns keep every feature of the set; the others may drop features.
    while (best.found.examples_found < n && mode != QueryMode::exact && std::popcount(mask) > 2) {
        Candidate next = best;
        FeatureCode next_mask = 0;
        const int bits = kSetSize[static_cast<int>(set)];
        for (int drop = 1; drop <= 2 && !next_mask; ++drop)  // one feature less, else two
            for (int b = 0; b < bits; ++b)
                for (int c = drop == 1 ? b : b + 1; c < (drop == 1 ? b + 1 : bits); ++c) {
                    if (!(mask >> b & 1) || !(mask >> c & 1)) continue;
                    const auto fewer = static_cast<FeatureCode>(mask & ~(1u << b) & ~(1u << c));
                    Candidate candidate = learner.best_over(fewer);
                    if (candidate.better_than(next)) next = std::move(candidate), next_mask = fewer;
                }
        if (!next_mask) break;  // dropping features finds no more examples
        mask = next_mask, best = std::move(next);
    }
    // Bounds over every example the pattern finds: its start-to-fire time there.
    SegmentPattern p = best.pattern;
    if (slack > 0 && p.values.size() > 1) {
        double shortest = 0, longest = 0;
        bool any = false;
        for (const Hit& h : search_segment_pattern(learner.positives(), p)) {
            const double d = (h.fire - h.start) / fps;
            shortest = any ? std::min(shortest, d) : d;
            longest = any ? std::max(longest, d) : d;
            any = true;
        }
        if (any && longest > 0) p.min_s = shortest / slack, p.max_s = longest * slack;
    }
    learning = best.found;
    check_segment_pattern(p);
    return p;
}

SegmentPattern mirrored(const SegmentPattern& p) {
    SegmentPattern m = p;
    m.mask = mirror_in_set(p.set, p.mask);
    for (FeatureCode& v : m.values) v = mirror_in_set(p.set, v);
    return m;
}

std::vector<Hit> search_segment_pattern(const Index& index, const SegmentPattern& p, bool scan) {
    check_segment_pattern(p);
    const SetIndex& set = index.sets[static_cast<int>(p.set)];
    if (!set.present)
        throw std::invalid_argument("the index has no " + std::string(kSetNames[static_cast<int>(p.set)]) + " set");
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
