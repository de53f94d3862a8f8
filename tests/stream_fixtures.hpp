// Patterns and reference answers shared by the stream tests: sim performers' learned
// patterns, the offline search's fire frames, and a sink that records triggers.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/runtime/gated_template.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/skeleton.hpp"
#include "kinedex/stream/sink.hpp"

namespace kinedex::test {

using Fire = std::pair<int, std::int64_t>;  // (pattern, frame)

// Records every trigger; allocation-free after construction.
class CaptureSink final : public stream::Sink {
public:
    CaptureSink() { fired.reserve(100000); }
    void trigger(const stream::Trigger& t, const Pattern&, double) override { fired.emplace_back(t.pattern, t.frame); }
    std::vector<Fire> fired;
};

// Every frame's code of a motion in a pattern feature set.
std::vector<PatternCode> offline_codes(const Motion& m, PatternFeatures set);
LearnOptions in_set(PatternFeatures set);
// By frame, then pattern.
void sort_fires(std::vector<Fire>& f);
// What `search` fires (an index of the motion for segment patterns), sorted.
std::vector<Fire> offline_fires(const std::vector<Pattern>& ps, const Motion& m,
                                TemplateGating gating = TemplateGating::exhaustive);
// What a full-speed replay through the pipeline fires, sorted.
std::vector<Fire> replay_fires(const std::vector<Pattern>& ps, Motion m,
                               TemplateGating gating = TemplateGating::exhaustive);
// Motion templates learned from sim performers 1-3 (five actions, in the 31 and the 39).
const std::vector<Pattern>& sim_patterns();
// Segment patterns from sim performer 1's labelled actions.
const std::vector<Pattern>& sim_segment_patterns();
// Both, templates first.
std::vector<Pattern> all_sim_patterns();

}  // namespace kinedex::test
