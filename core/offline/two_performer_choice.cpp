#include "kinedex/core/offline/two_performer_choice.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

namespace kinedex {

float two_performer_threshold(std::span<const float> examples, std::span<const float> negatives) {
    assert(!examples.empty());
    std::vector<float> cuts;
    for (const auto list : {examples, negatives})
        for (const float d : list)
            if (std::isfinite(d)) cuts.push_back(d);
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    if (cuts.empty()) return 0.1f;  // as choose_threshold: nothing finite to cut between
    auto wrong_at = [&](float cut) {
        const auto missed = std::count_if(examples.begin(), examples.end(), [&](float d) { return d > cut; });
        const auto let_in = std::count_if(negatives.begin(), negatives.end(), [&](float d) { return d <= cut; });
        return static_cast<long>(missed + let_in);
    };
    auto next_after = [&](std::size_t i) { return i + 1 < cuts.size() ? cuts[i + 1] : cuts[i] * 1.25f + 0.005f; };
    std::vector<long> wrong(cuts.size());
    for (std::size_t i = 0; i < cuts.size(); ++i) wrong[i] = wrong_at(cuts[i]);
    const long fewest = *std::min_element(wrong.begin(), wrong.end());
    std::size_t best = cuts.size();
    for (std::size_t i = 0; i < cuts.size(); ++i) {
        if (wrong[i] > fewest + kTwoPerformerCutSlackClips) continue;
        if (best == cuts.size() || next_after(i) - cuts[i] > next_after(best) - cuts[best]) best = i;
    }
    return 0.5f * (cuts[best] + next_after(best));
}

}  // namespace kinedex
