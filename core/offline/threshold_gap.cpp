#include "kinedex/core/offline/threshold_gap.hpp"

#include <algorithm>
#include <limits>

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

}  // namespace kinedex
