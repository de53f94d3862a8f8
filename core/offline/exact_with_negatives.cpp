#include "kinedex/core/offline/exact_with_negatives.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "kinedex/core/offline/pattern_choice.hpp"

namespace kinedex {

std::optional<ExactWithNegativesChoice> choose_exact_with_negatives(std::span<const ExamplesAloneCandidate> candidates,
                                                                    std::span<const std::vector<float>> negatives,
                                                                    bool mirror_negatives) {
    assert(negatives.size() == candidates.size());
    std::optional<ExactWithNegativesChoice> out;
    float nearest_negative = 0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
        const ExamplesAloneCandidate& k = candidates[i];
        if (!agrees_exactly(k)) continue;
        const float tau = exact_threshold(k, mirror_negatives);
        float nearest = std::numeric_limits<float>::infinity();
        for (float d : negatives[i]) nearest = std::min(nearest, d);
        if (!(nearest > tau)) continue;  // a negative within the cut: the exact agreement is not the motion's alone
        if (out && k.specified <= candidates[out->chosen].specified) continue;
        out = ExactWithNegativesChoice{i, tau, {}};
        nearest_negative = nearest;
    }
    if (out) {
        const ExamplesAloneCandidate& k = candidates[out->chosen];
        std::vector<float> near;
        for (float d : k.left_out)
            if (std::isfinite(d)) near.push_back(d);
        out->why = fmt::format(
            "every performer left out agrees exactly in the {} (largest {:.3f}, at rest {:.3f} in the median, the "
            "nearest negative {:.3f}), threshold {:.3f} halfway above it",
            feature_count(k.set), *std::max_element(near.begin(), near.end()), median(k.at_rest), nearest_negative,
            out->threshold);
    }
    return out;
}

}  // namespace kinedex
