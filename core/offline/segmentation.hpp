// Adaptive segmentation (spec §7.1): maximal runs of equal feature vectors.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "kinedex/core/runtime/feature_names.hpp"

namespace kinedex {

struct Segment {
    std::int32_t start = 0;   // first frame
    std::int32_t length = 0;  // frames
    FeatureCode code = 0;     // the feature vector, as a bit mask
    friend bool operator==(const Segment&, const Segment&) = default;
};

using SegmentSequence = std::vector<Segment>;

// Segments of one set, looking only at the features in `mask` (all of the set by default).
SegmentSequence segment(std::span<const FrameCodes> features, FeatureSet set, FeatureCode mask = 0xFFFF);

}  // namespace kinedex
