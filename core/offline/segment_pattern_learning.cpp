#include "kinedex/core/offline/segment_pattern_learning.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <optional>
#include <tuple>

#include "kinedex/core/offline/segment_pattern_search.hpp"
#include "kinedex/core/runtime/error.hpp"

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

// The pattern with fuzzy elements (spec §7.2): each example's segments over the pattern's
// features aligned to its elements (in order, each element taking a run of one or more of
// them, mismatches fewest: a small DTW). An element then allows every vector that agrees
// with its own on the features where all the vectors aligned to it agree: the examples'
// disagreement left open at that step only, where dropping a feature would open it at every
// step. A vector a neighbour allows already is left out (adaptive patterns stay
// admissible). Fuzzy mode takes one segment per element, so only examples with as many
// segments align. An element leaves at most kMostOpen features open (8 vectors): more
// would be a step that hardly matters, and a long list for the file and the live bank.
constexpr int kMostOpen = 3;
SegmentPattern fuzzy_elements_from(SegmentPattern p, const std::vector<std::vector<FeatureCode>>& examples) {
    const std::size_t n = p.values.size();
    std::vector<FeatureCode> disagree(n, 0);  // per element, features an aligned vector differs on
    for (const std::vector<FeatureCode>& x : examples) {
        const std::size_t m = x.size();
        if (m < n || (p.mode != QueryMode::adaptive && m != n)) continue;
        // cost[j][i]: fewest mismatches with segment j aligned to element i.
        constexpr int kFar = 1 << 20;
        std::vector<std::vector<int>> cost(m, std::vector<int>(n, kFar));
        auto miss = [&](std::size_t j, std::size_t i) { return x[j] == p.values[i] ? 0 : 1; };
        cost[0][0] = miss(0, 0);
        for (std::size_t j = 1; j < m; ++j)
            for (std::size_t i = 0; i < n && i <= j; ++i) {
                const int stay = p.mode == QueryMode::adaptive ? cost[j - 1][i] : kFar;
                const int step = i > 0 ? cost[j - 1][i - 1] : kFar;
                cost[j][i] = std::min(stay, step) + miss(j, i);
            }
        for (std::size_t j = m, i = n - 1; j-- > 0;) {
            disagree[i] |= static_cast<FeatureCode>(x[j] ^ p.values[i]);
            if (j > 0 && i > 0 && (p.mode != QueryMode::adaptive || cost[j - 1][i - 1] <= cost[j - 1][i])) --i;
        }
    }
    p.alternatives.assign(n, {});
    for (std::size_t i = 0; i < n; ++i) {
        const FeatureCode open = disagree[i] & p.mask;
        if (std::popcount(open) > kMostOpen) continue;  // too many to list: the examples stay unfound
        // Every vector differing from the element's own on open features only.
        for (FeatureCode d = open; d != 0; d = static_cast<FeatureCode>((d - 1) & open)) {
            const auto v = static_cast<FeatureCode>(p.values[i] ^ d);
            const bool clash = p.mode == QueryMode::adaptive &&
                               ((i > 0 && element_allows(p, i - 1, v)) || (i + 1 < n && p.values[i + 1] == v));
            if (!clash) p.alternatives[i].push_back(v);
        }
        std::sort(p.alternatives[i].begin(), p.alternatives[i].end());
    }
    if (!has_alternatives(p)) p.alternatives.clear();
    return p;
}

struct SegmentCandidate {
    SegmentPattern pattern;
    SegmentLearning found{-1, 0};
    bool better_than(const SegmentCandidate& o) const { return found.beats(o.found); }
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

    // The best pattern over exactly these features: each example's segments tried, as
    // they are and (fuzzy, not exact) with what all the examples show at each step.
    SegmentCandidate best_over(FeatureCode mask, bool fuzzy_elements = false) const {
        std::vector<SegmentPattern> tried;
        for (const auto& e : examples_) tried.push_back(segment_pattern_from_example(e, fps_, set_, mask, mode_, 0));
        std::vector<std::vector<FeatureCode>> sequences;  // each example's masked segment vectors
        if (fuzzy_elements)
            for (const SegmentPattern& p : tried) sequences.push_back(p.values);
        const bool any_long =
            std::any_of(tried.begin(), tried.end(), [](const auto& p) { return p.values.size() > 1; });
        SegmentCandidate best;
        auto consider = [&](SegmentPattern p) {
            SegmentCandidate c{std::move(p), {}};
            // Durations aside: the bounds are set from the examples found afterwards.
            c.found = {found_in(positives_, c.pattern), found_in(negatives_, c.pattern)};
            if (best.found.examples_found < 0 || c.better_than(best)) best = std::move(c);
        };
        for (SegmentPattern& p : tried) {
            if (any_long && p.values.size() < 2) continue;
            // The fuzzy one only where it does better (a tie keeps the plainer).
            std::optional<SegmentPattern> fuzzy;
            if (fuzzy_elements && mode_ != QueryMode::exact) fuzzy = fuzzy_elements_from(p, sequences);
            consider(std::move(p));
            if (fuzzy && has_alternatives(*fuzzy)) consider(std::move(*fuzzy));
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
    if (examples.empty()) throw Error("no example to learn from");
    const SegmentLearner learner(examples, negatives, fps, set, mode);
    const int n = static_cast<int>(examples.size());
    mask = static_cast<FeatureCode>(mask & full_mask(set));
    SegmentCandidate best = learner.best_over(mask);
    // Exact patterns keep every feature of the set; the others may drop features.
    while (best.found.examples_found < n && mode != QueryMode::exact && std::popcount(mask) > 2) {
        SegmentCandidate next = best;
        FeatureCode next_mask = 0;
        const int bits = kSetSize[static_cast<int>(set)];
        for (int drop = 1; drop <= 2 && !next_mask; ++drop)  // one feature less, else two
            for (int b = 0; b < bits; ++b)
                for (int c = drop == 1 ? b : b + 1; c < (drop == 1 ? b + 1 : bits); ++c) {
                    if (!(mask >> b & 1) || !(mask >> c & 1)) continue;
                    const auto fewer = static_cast<FeatureCode>(mask & ~(1u << b) & ~(1u << c));
                    SegmentCandidate candidate = learner.best_over(fewer);
                    if (candidate.better_than(next)) next = std::move(candidate), next_mask = fewer;
                }
        if (!next_mask) break;  // dropping features finds no more examples
        mask = next_mask, best = std::move(next);
    }
    // Examples still unfound: each step allows what the examples show there (fuzzy
    // elements). Only then: in place of dropping features, fuzzy elements found the
    // training examples as well but other performers less (docs/design.md).
    if (best.found.examples_found < n && mode != QueryMode::exact && n > 1)
        if (SegmentCandidate fuzzy = learner.best_over(mask, true); fuzzy.better_than(best)) best = std::move(fuzzy);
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

std::vector<FeatureSet> every_index_set() {
    std::vector<FeatureSet> out;
    for (int s = 0; s < kSetCount; ++s) out.push_back(static_cast<FeatureSet>(s));
    return out;
}

SegmentPattern learn_segment_pattern_in_sets(const std::vector<std::vector<FrameCodes>>& examples,
                                             const std::vector<std::vector<FrameCodes>>& negatives, double fps,
                                             const std::vector<FeatureSet>& sets, double slack,
                                             SegmentLearning& learning) {
    assert(!sets.empty());
    SegmentPattern best;
    learning = {-1, 0};
    for (const FeatureSet set : sets) {
        SegmentLearning found;
        SegmentPattern p =
            learn_segment_pattern(examples, negatives, fps, set, full_mask(set), QueryMode::adaptive, slack, found);
        if (learning.examples_found < 0 || found.beats(learning)) best = std::move(p), learning = found;
    }
    return best;
}

}  // namespace kinedex
