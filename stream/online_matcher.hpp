// The online matcher: every loaded pattern compiled into core's PatternBank, whose
// decisions are those of `search`'s PatternTracker, so live triggers are exactly the
// offline hits' fire frames.
#pragma once
#include <vector>

#include "core/pattern_bank.hpp"
#include "stream/frame.hpp"
#include "stream/trigger_fanout.hpp"

namespace kinedex::stream {

class OnlineMatcher {
public:
    OnlineMatcher(const std::vector<Pattern>& patterns, double fps) : bank_(patterns, fps) {}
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
    const PatternBank& bank() const { return bank_; }
    bool uses_templates() const { return bank_.uses(PatternFeatures::templates39); }

private:
    PatternBank bank_;
};

}  // namespace kinedex::stream
