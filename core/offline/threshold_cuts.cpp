#include "kinedex/core/offline/threshold_cuts.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace kinedex {

std::vector<float> distinct_cuts(std::span<const float> examples, std::span<const float> negatives) {
    std::vector<float> cuts;
    for (const auto list : {examples, negatives})
        for (const float d : list)
            if (std::isfinite(d)) cuts.push_back(d);
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    return cuts;
}

float next_cut(std::span<const float> cuts, std::size_t i) {
    assert(i < cuts.size());
    return i + 1 < cuts.size() ? cuts[i + 1] : cuts[i] * 1.25f + 0.005f;
}

float halfway_past(std::span<const float> cuts, std::size_t i) {
    return 0.5f * (cuts[i] + next_cut(cuts, i));
}

}  // namespace kinedex
