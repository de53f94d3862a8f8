#include "kinedex/core/offline/threshold_gap.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <vector>

#include "kinedex/core/offline/threshold_cuts.hpp"

namespace kinedex {

float threshold_gap(std::span<const float> examples, std::span<const float> negatives, float threshold) {
    float farthest = 0, nearest = std::numeric_limits<float>::infinity();
    for (const float d : examples)
        if (d <= threshold) farthest = std::max(farthest, d);
    for (const float d : negatives)
        if (d > threshold) nearest = std::min(nearest, d);
    return nearest - farthest;
}

bool widest_gap_first(int errors, float gap, int than_errors, float than_gap) {
    if (errors != than_errors) return errors < than_errors;
    return gap > than_gap;
}

float widest_gap_threshold(std::span<const float> examples, std::span<const float> negatives) {
    std::vector<float> pos(examples.begin(), examples.end()), neg(negatives.begin(), negatives.end());
    std::sort(pos.begin(), pos.end());
    std::sort(neg.begin(), neg.end());
    const std::vector<float> cuts = distinct_cuts(pos, neg);
    if (cuts.empty()) return 0.1f;
    std::size_t best = 0;
    int best_errors = std::numeric_limits<int>::max();
    float best_gap = 0;
    for (std::size_t i = 0; i < cuts.size(); ++i) {
        const float cut = cuts[i];
        const auto pos_within = std::upper_bound(pos.begin(), pos.end(), cut);
        const auto neg_beyond = std::upper_bound(neg.begin(), neg.end(), cut);
        const auto errors =
            static_cast<int>(std::distance(pos_within, pos.end()) + std::distance(neg.begin(), neg_beyond));
        const float farthest = pos_within == pos.begin() ? 0.0f : *std::prev(pos_within);
        const float nearest = neg_beyond == neg.end() ? std::numeric_limits<float>::infinity() : *neg_beyond;
        if (widest_gap_first(errors, nearest - farthest, best_errors, best_gap))
            best = i, best_errors = errors, best_gap = nearest - farthest;
    }
    // Raised for rounding, but never to the next distance: that clip stays beyond.
    const float raised = halfway_past(cuts, best) * (1 + kHalfwayRounding);
    return std::min(raised, std::nextafter(next_cut(cuts, best), 0.0f));
}

}  // namespace kinedex
