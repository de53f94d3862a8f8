// The online matcher: the loaded motion templates compiled into core's PatternBank (fed
// every frame; its decisions are those of `search`'s search_pattern) and the segment
// patterns into its SegmentPatternBank (fed segment events; its decisions are those of
// search_segment_pattern), so live triggers are exactly the offline hits' fire frames.
#pragma once
#include <vector>

#include "kinedex/core/runtime/pattern_bank.hpp"
#include "kinedex/core/runtime/segment_pattern_bank.hpp"

namespace kinedex::stream {

class OnlineMatcher {
public:
    // The patterns must outlive the matcher. Allocates here only.
    OnlineMatcher(const std::vector<Pattern>& patterns, double fps, TemplateGating gating = TemplateGating::exhaustive)
        : bank_(patterns, fps, gating), segments_(patterns, fps) {}
    // Feeds one frame's features (both sets; the 39 only matter when uses_templates());
    // calls fire(pattern, score) for each motion-template pattern that fires on it, in
    // pattern order.
    template <class Fire>
    void push(const PatternFrame& codes, std::int64_t frame, Fire&& fire) {
        bank_.push(codes, frame, [&](int pattern, const PatternHit& hit) { fire(pattern, hit.score); });
    }
    // The same decisions a template at a time: calls fire(template, score) for each template that fires on it, in
    // template order (each stands for its patterns, bank().members(template)).
    template <class Fire>
    void push_templates(const PatternFrame& codes, std::int64_t frame, Fire&& fire) {
        bank_.push_templates(codes, frame, [&](int t, const PatternHit& hit) { fire(t, hit.score); });
    }
    // A segment event (the online segmenter's); calls fire(pattern) for each segment
    // pattern that fires on it.
    template <class Fire>
    void on_segment(FeatureSet set, FeatureCode code, std::int64_t frame, Fire&& fire) {
        segments_.on_segment(set, code, frame, [&](int pattern, const Hit&) { fire(pattern); });
    }
    const PatternBank& bank() const { return bank_; }
    const SegmentPatternBank& segment_bank() const { return segments_; }
    bool uses_segments() const { return !segments_.empty(); }
    // Whether a template needs the 39 (the 51 include them), and the twelve direction features.
    // The 39 are needed by patterns in the 39 or the 51; the direction tracker by the 51 or the 20.
    bool uses_templates() const {
        return bank_.uses(PatternFeatures::templates39) || bank_.uses(PatternFeatures::directional51);
    }
    bool uses_directions() const {
        return bank_.uses(PatternFeatures::directional51) || bank_.uses(PatternFeatures::gestures20) ||
               bank_.uses(PatternFeatures::gait11) || bank_.uses(PatternFeatures::gait12) ||
               bank_.uses(PatternFeatures::gestures22);
    }

private:
    PatternBank bank_;
    SegmentPatternBank segments_;
};

}  // namespace kinedex::stream
