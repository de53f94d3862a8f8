#include "kinedex/core/offline/segmentation.hpp"

namespace kinedex {

SegmentSequence segment(std::span<const FrameCodes> features, FeatureSet set, FeatureCode mask) {
    SegmentSequence out;
    const int s = static_cast<int>(set);
    mask = static_cast<FeatureCode>(mask & full_mask(set));
    const auto n = static_cast<std::int32_t>(features.size());
    std::int32_t start = 0;
    for (std::int32_t f = 1; f <= n; ++f) {
        if (f == n || (features[f][s] & mask) != (features[start][s] & mask)) {
            out.push_back({start, f - start, static_cast<FeatureCode>(features[start][s] & mask)});
            start = f;
        }
    }
    return out;
}

}  // namespace kinedex
