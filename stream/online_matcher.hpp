// The online matcher: the loaded motion templates compiled into core's PatternBank (fed
// every frame; its decisions are those of `search`'s PatternTracker) and the segment
// patterns into its SegmentPatternBank (fed segment events; its decisions are those of
// search_segment_pattern), so live triggers are exactly the offline hits' fire frames.
#pragma once
#include <vector>

#include "core/runtime/mt_matcher.hpp"
#include "core/runtime/pattern_bank.hpp"
#include "core/runtime/segment_pattern_bank.hpp"
#include "stream/frame.hpp"
#include "stream/trigger_fanout.hpp"

namespace kinedex::stream {

class OnlineMatcher {
public:
    OnlineMatcher(const std::vector<Pattern>& patterns, double fps) : bank_(patterns, fps), segments_(patterns, fps) {}
    // Feeds one frame's features (both sets; the 39 only matter when uses_templates());
    // calls fire(trigger) for each pattern that fires on it.
    template <class Fire>
    void push(const PatternFrame& codes, std::int64_t frame, Fire&& fire) {
        bank_.push(codes, frame, [&](int pattern, const PatternHit& hit) {
            fire(Trigger{static_cast<std::int32_t>(pattern), frame, 0.0, 0, hit.score});
        });
    }
    // The same decisions a template at a time (see trigger_fanout.hpp).
    template <class Fire>
    void push_templates(const PatternFrame& codes, std::int64_t frame, Fire&& fire) {
        bank_.push_templates(codes, frame, [&](int t, const PatternHit& hit) {
            fire(TemplateFire{static_cast<std::int32_t>(t), frame, 0, hit.score});
        });
    }
    // A segment event (the online segmenter's); calls fire(event) for each segment pattern
    // that fires on it, as a TemplateFire naming the pattern.
    template <class Fire>
    void on_segment(FeatureSet set, FeatureCode code, std::int64_t frame, Fire&& fire) {
        segments_.on_segment(set, code, frame, [&](int pattern, const Hit&) {
            fire(TemplateFire{-1, frame, 0, 0, static_cast<std::int32_t>(pattern)});
        });
    }
    const PatternBank& bank() const { return bank_; }
    const SegmentPatternBank& segment_bank() const { return segments_; }
    bool uses_segments() const { return !segments_.empty(); }
    bool uses_templates() const { return bank_.uses(PatternFeatures::templates39); }

private:
    PatternBank bank_;
    SegmentPatternBank segments_;
};

}  // namespace kinedex::stream
