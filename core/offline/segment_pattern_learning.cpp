#include "kinedex/core/offline/segment_pattern_learning.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <tuple>

#include "kinedex/core/offline/segment_pattern_search.hpp"

namespace kinedex {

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

}  // namespace kinedex
