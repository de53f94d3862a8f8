// One generation of a pipeline's patterns: the patterns and their online matcher, built on
// any thread but the per-frame one (everything allocated here), handed to the per-frame
// stage between frames (FrameStage::use) and to the sink thread by the event that follows
// (PatternsSwapped). A running pipeline takes a new generation without stopping
// (Pipeline::swap_patterns): the performer's freshly learned gesture goes live.
#pragma once
#include <atomic>
#include <vector>

#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/stream/online_matcher.hpp"

namespace kinedex::stream {

struct PatternSet {
    PatternSet(std::vector<Pattern> p, double fps, TemplateGating gating = TemplateGating::exhaustive)
        : patterns(std::move(p)), matcher(patterns, fps, gating) {
        for (std::size_t i = 0; i < patterns.size(); ++i)
            if (patterns[i].segment_pattern()) segment_patterns.push_back(static_cast<int>(i));
        segment_progress.assign(patterns.size(), 0.0f);
    }
    PatternSet(const PatternSet&) = delete;  // the matcher refers to `patterns`
    PatternSet& operator=(const PatternSet&) = delete;

    std::vector<Pattern> patterns;
    OnlineMatcher matcher;
    std::vector<int> segment_patterns;    // the segment patterns' indexes
    std::vector<float> segment_progress;  // per pattern (SegmentPatternBank::progress)
    // Set by the sink thread once no event of this generation is left to deliver: its
    // owner may then free it.
    mutable std::atomic<bool> retired{false};
};

}  // namespace kinedex::stream
