// What `kinedex eval` counts: clips found and missed, and what the keyframe gate loses.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "kinedex/core/runtime/mt_matcher.hpp"

namespace kinedex {

struct Counts {
    int tp = 0, fp = 0, fn = 0;
    void add(bool found, bool relevant) {
        if (found && relevant)
            ++tp;
        else if (found)
            ++fp;
        else if (relevant)
            ++fn;
    }
    double precision() const { return tp + fp ? static_cast<double>(tp) / (tp + fp) : 0; }
    double recall() const { return tp + fn ? static_cast<double>(tp) / (tp + fn) : 0; }
    double f1() const { return 2.0 * tp / std::max(1, 2 * tp + fp + fn); }
    Counts& operator+=(const Counts& o) {
        tp += o.tp, fp += o.fp, fn += o.fn;
        return *this;
    }
};

// What the keyframe gate loses against the exhaustive DTW (the reference it is measured
// by): the exhaustive search's hits, and how many of them the gated search also fires
// (same frame); the clips it finds, and how many of them the gated search also finds.
struct GateLoss {
    std::int64_t hits = 0, hits_kept = 0, clips = 0, clips_kept = 0;
    void add(const std::vector<PatternHit>& exhaustive, const std::vector<PatternHit>& gated) {
        hits += static_cast<std::int64_t>(exhaustive.size());
        for (const PatternHit& h : exhaustive)
            hits_kept += std::any_of(gated.begin(), gated.end(), [&](const PatternHit& g) { return g.fire == h.fire; });
        clips += !exhaustive.empty();
        clips_kept += !exhaustive.empty() && !gated.empty();
    }
    GateLoss& operator+=(const GateLoss& o) {
        hits += o.hits, hits_kept += o.hits_kept, clips += o.clips, clips_kept += o.clips_kept;
        return *this;
    }
    double hit_loss() const { return hits ? 1.0 - static_cast<double>(hits_kept) / static_cast<double>(hits) : 0; }
    double clip_loss() const { return clips ? 1.0 - static_cast<double>(clips_kept) / static_cast<double>(clips) : 0; }
};

}  // namespace kinedex
