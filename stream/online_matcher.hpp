// The online matcher: every loaded pattern's PatternTracker (core), the same firing rule
// that `search` uses, so live triggers are exactly the offline hits' fire frames.
#pragma once
#include <vector>

#include "core/pattern.hpp"
#include "stream/frame.hpp"

namespace kinedex::stream {

class OnlineMatcher {
public:
    OnlineMatcher(const std::vector<Pattern>& patterns, double fps);
    // Feeds one frame's features; calls fire(trigger) for each pattern that fires on it.
    template <class Fire>
    void push(const FrameCodes& codes, std::int64_t frame, Fire&& fire) {
        PatternHit hit;
        for (std::size_t p = 0; p < trackers_.size(); ++p)
            if (trackers_[p].push(codes, frame, hit)) fire(Trigger{static_cast<std::int32_t>(p), frame, 0.0, 0, hit.score});
    }

private:
    std::vector<PatternTracker> trackers_;
};

}  // namespace kinedex::stream
