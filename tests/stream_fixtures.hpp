// Patterns and reference answers shared by the stream tests: sim performers' learned
// patterns, the offline search's fire frames, and a sink that records triggers.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/runtime/gated_template.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/skeleton.hpp"
#include "kinedex/sim/humanoid.hpp"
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
// A template of one action learned in `set` from sim sessions' labelled takes of it, the
// other actions as negatives (the sim's 120 Hz decimated to the template rate).
Pattern learn_sim_action(const std::string& name, const std::vector<sim::Session>& sessions, sim::Action action,
                         PatternFeatures set);
// Expects a motion template in `set` to come back the same through its pattern file.
void expect_same_through_file(const Pattern& p, PatternFeatures set);
// The label a fire at `frame` belongs to: the action it falls in, or ends at most 30 frames
// (a quarter second) before; labels.end() when none.
std::vector<sim::Label>::const_iterator label_of_fire(const sim::Session& s, std::int64_t frame);
// Motion templates learned from sim performers 1-3 (five actions, in the 31 and the 39).
const std::vector<Pattern>& sim_patterns();
// Segment patterns from sim performer 1's labelled actions.
const std::vector<Pattern>& sim_segment_patterns();
// Both, templates first.
std::vector<Pattern> all_sim_patterns();

}  // namespace kinedex::test
