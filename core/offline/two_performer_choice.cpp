#include "kinedex/core/offline/two_performer_choice.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace kinedex {
namespace {

// The clips a cut finds: examples and negatives at or below it.
struct Found {
    long examples = 0, negatives = 0;
};

}  // namespace

float two_performer_threshold(std::span<const float> examples, std::span<const float> negatives) {
    assert(!examples.empty());
    std::vector<float> cuts;
    for (const auto list : {examples, negatives})
        for (const float d : list)
            if (std::isfinite(d)) cuts.push_back(d);
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    if (cuts.empty()) return 0.1f;  // as choose_threshold: nothing finite to cut between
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
    auto next_after = [&](std::size_t i) { return i + 1 < cuts.size() ? cuts[i + 1] : cuts[i] * 1.25f + 0.005f; };
    auto moved = [&](std::size_t i) {
        return std::labs(found[i].examples - found[f1_best].examples) +
               std::labs(found[i].negatives - found[f1_best].negatives);
    };
    auto room = [&](std::size_t i) { return next_after(i) - cuts[i]; };
    std::size_t best = cuts.size();
    for (std::size_t i = 0; i < cuts.size(); ++i)
        if (moved(i) <= kTwoPerformerCutClipsMoved && (best == cuts.size() || room(i) > room(best))) best = i;
    return 0.5f * (cuts[best] + next_after(best));
}

}  // namespace kinedex
