#include "kinedex/core/offline/two_performer_choice.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "kinedex/core/offline/threshold_cuts.hpp"

namespace kinedex {
namespace {

// The clips a cut finds: examples and negatives at or below it.
struct Found {
    long examples = 0, negatives = 0;
};

}  // namespace

float two_performer_threshold(std::span<const float> examples, std::span<const float> negatives) {
    assert(!examples.empty());
    const std::vector<float> cuts = distinct_cuts(examples, negatives);
    if (cuts.empty()) return 0.1f;  // nothing finite to cut between
    auto at_or_below = [](std::span<const float> list, float cut) {
        return static_cast<long>(std::count_if(list.begin(), list.end(), [&](float d) { return d <= cut; }));
    };
    const auto n = static_cast<long>(examples.size());
    std::vector<Found> found(cuts.size());
    std::size_t f1_best = 0;
    double best_f1 = -1;
    for (std::size_t i = 0; i < cuts.size(); ++i) {
        found[i] = {at_or_below(examples, cuts[i]), at_or_below(negatives, cuts[i])};
        const long tp = found[i].examples, wrong = found[i].negatives + (n - tp);
        const double f1 = 2.0 * static_cast<double>(tp) / std::max(1.0, 2.0 * static_cast<double>(tp) + wrong);
        if (f1 > best_f1 + 1e-12) best_f1 = f1, f1_best = i;
    }
    auto moved = [&](std::size_t i) {
        return std::labs(found[i].examples - found[f1_best].examples) +
               std::labs(found[i].negatives - found[f1_best].negatives);
    };
    auto room = [&](std::size_t i) { return next_cut(cuts, i) - cuts[i]; };
    std::size_t best = cuts.size();
    for (std::size_t i = 0; i < cuts.size(); ++i)
        if (moved(i) <= kTwoPerformerCutClipsMoved && (best == cuts.size() || room(i) > room(best))) best = i;
    return halfway_past(cuts, best);
}

}  // namespace kinedex
