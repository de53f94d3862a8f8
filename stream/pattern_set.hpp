// One generation of a pipeline's patterns: the patterns and, for each performer of the
// stream, their online matcher, built on any thread but the per-frame one (everything
// allocated here), handed to the per-frame stages between frames (FrameStage::use) and to
// the sink thread after them, both through PatternSetHandOff. A running pipeline takes a
// new generation without stopping (Pipeline::swap_patterns): the performer's freshly
// learned gesture goes live, for every performer of the stream at once, each matching
// with state of its own.
//
// Which thread touches what: the per-frame thread runs each performer's `matcher` (its
// banks' state) and writes its `segment_progress`; the sink thread reads `patterns` and
// the template banks' membership (PatternBank::membership(), fixed at construction);
// neither reads what the other writes.
#pragma once
#include <cassert>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/stream/online_matcher.hpp"

namespace kinedex::stream {

// One performer's matching of a set's patterns: the state a stage changes frame by frame.
struct PerformerMatching {
    PerformerMatching(const std::vector<Pattern>& patterns, double fps, TemplateGating gating)
        : matcher(patterns, fps, gating), segment_progress(patterns.size(), 0.0f) {}
    OnlineMatcher matcher;
    std::vector<float> segment_progress;  // per pattern (SegmentPatternBank::progress): the per-frame thread's
};

struct PatternSet {
    // One performer's (or any one stage's).
    PatternSet(std::vector<Pattern> p, double fps, TemplateGating gating = TemplateGating::exhaustive)
        : PatternSet(std::move(p), std::span<const double>(&fps, 1), gating) {}
    // A matching for each performer, at its rate (Source::performers; 1 to kMaxPerformers).
    PatternSet(std::vector<Pattern> p, std::span<const double> performer_fps,
               TemplateGating gating = TemplateGating::exhaustive)
        : patterns(std::move(p)) {
        assert(!performer_fps.empty());
        for (std::size_t i = 0; i < patterns.size(); ++i)
            if (patterns[i].segment_pattern()) segment_patterns.push_back(static_cast<int>(i));
        for (const double fps : performer_fps)
            matchings.push_back(std::make_unique<PerformerMatching>(patterns, fps, gating));
    }
    PatternSet(const PatternSet&) = delete;  // the matchers refer to `patterns`
    PatternSet& operator=(const PatternSet&) = delete;

    int performers() const { return static_cast<int>(matchings.size()); }
    // The matching performer k's stage uses: its own, or the only one of a set made for one
    // performer (a stage alone, tests).
    PerformerMatching& matching_for(int performer) { return *matchings[slot_of(performer)]; }
    const PerformerMatching& matching_for(int performer) const { return *matchings[slot_of(performer)]; }
    // Performer k's templates' membership (the same templates for every performer).
    const TemplateMembers& membership(int performer = 0) const {
        return matching_for(performer).matcher.bank().membership();
    }

    std::vector<Pattern> patterns;
    std::vector<int> segment_patterns;                          // the segment patterns' indexes
    std::vector<std::unique_ptr<PerformerMatching>> matchings;  // performer 0's on
    // Its number among a run's sets (0: the first), set by PatternSetHandOff::post before
    // any other thread sees it.
    std::int64_t generation = 0;

private:
    std::size_t slot_of(int performer) const {
        assert(performer >= 0 && (performers() == 1 || performer < performers()));
        return performers() == 1 ? 0 : static_cast<std::size_t>(performer);
    }
};

}  // namespace kinedex::stream
