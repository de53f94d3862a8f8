// The online segmenter: a segment event the moment a set's feature vector changes.
#pragma once
#include <array>
#include <cstdint>

#include "kinedex/core/runtime/feature_names.hpp"

namespace kinedex::stream {

struct SegmentEvent {
    FeatureSet set;
    std::int64_t start;          // first frame of the new segment
    FeatureCode code;            // its feature vector
    std::int64_t closed_length;  // length of the segment it closes (0 at the stream start)
};

class OnlineSegmenter {
public:
    template <class Emit>
    void push(const FrameCodes& codes, std::int64_t frame, Emit&& emit) {
        for (int s = 0; s < kSetCount; ++s) {
            if (started_ && codes[s] == current_[s]) continue;
            emit(SegmentEvent{static_cast<FeatureSet>(s), frame, codes[s], started_ ? frame - start_[s] : 0});
            current_[s] = codes[s];
            start_[s] = frame;
        }
        started_ = true;
    }

private:
    bool started_ = false;
    FrameCodes current_{};
    std::array<std::int64_t, kSetCount> start_{};
};

}  // namespace kinedex::stream
