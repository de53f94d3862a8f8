#include "kinedex/stream/frame_stage.hpp"

#include <algorithm>
#include <cmath>

namespace kinedex::stream {

void FrameStage::setup(const StreamSetup& s) {
    kinematics_.emplace(s);
    context_ = kinematics_->make_context();
    tracker_.reset(s.units, s.fps);
    template_tracker_.reset(s.units, s.fps);
    direction_tracker_.reset(s.units, s.fps);
    segmenter_ = OnlineSegmenter{};
    own_set_ = std::make_unique<PatternSet>(patterns_, s.fps, gating_);
    set_ = own_set_.get();
    // A stage that may be handed other patterns computes the 39 whatever the first set needs
    // (unless keep_history said not to): a template in them swapped in later finds them,
    // their windows and hysteresis, warm.
    const std::size_t kept = history_seconds_ > 0 ? static_cast<std::size_t>(std::ceil(history_seconds_ * s.fps)) : 0;
    track_templates_ = set_->matcher.uses_templates() || (kept > 0 && history_templates39_);
    track_directions_ = set_->matcher.uses_directions() || (kept > 0 && history_templates39_);
    track_segments_ = set_->matcher.uses_segments();
    kept_frames_.reset(kept);
    kept_segments_.reset(kept * kSetCount);  // at most one event a set a frame
    if (tap_) tap_->setup(s.fps);
    latency_ = std::make_unique<LatencyHistogram>();
    processed_ = segments_ = filled_ = 0;
    last_index_ = -1;
    max_fill_ = static_cast<std::int64_t>(s.fps / 4);
    continuous_every_ = continuous_hz_ > 0 ? std::max<std::int64_t>(1, std::llround(s.fps / continuous_hz_)) : 0;
    finished_ = false;
}

const PatternSet& FrameStage::use(PatternSet& next) {
    assert(ready() && !finished_);
    // The history in the order the frames came: a frame's segment events, then its codes.
    std::int64_t s = 0;
    const bool segments_matter = next.matcher.uses_segments();
    for (std::int64_t i = 0; i < kept_frames_.size(); ++i) {
        const KeptFrame& f = kept_frames_[i];
        for (; s < kept_segments_.size() && kept_segments_[s].frame <= f.frame; ++s) {
            const KeptSegment& e = kept_segments_[s];
            if (segments_matter && e.frame == f.frame) next.matcher.on_segment(e.set, e.code, e.start, [](int) {});
        }
        next.matcher.push_templates(f.codes, f.frame, [](int, float) {});
    }
    const PatternSet& before = *set_;
    set_ = &next;
    track_templates_ = track_templates_ || next.matcher.uses_templates();
    track_directions_ = track_directions_ || next.matcher.uses_directions();
    track_segments_ = next.matcher.uses_segments();
    return before;
}

// Deferred frames' kinematics, a run of consecutive ones (up to kFkLanes) at a time.
void FrameStage::resolve_deferred(std::span<QueuedFrame> frames) {
    for (std::size_t i = 0; i < frames.size();) {
        if (!std::holds_alternative<DeferredFrame>(frames[i])) {
            ++i;
            continue;
        }
        const float* rows[kFkLanes];
        Vec3* joints[kFkLanes];
        std::size_t count = 0;
        for (; count < kFkLanes && i + count < frames.size(); ++count) {
            const auto* d = std::get_if<DeferredFrame>(&frames[i + count]);
            if (!d) break;
            rows[count] = d->channels;
            const DeferredFrame deferred = *d;
            PoseFrame& pose = frames[i + count].emplace<PoseFrame>();
            pose.index = deferred.index;
            pose.arrival_ns = deferred.arrival_ns;
            joints[count] = pose.joints.data();
        }
        kinematics_->run_rows({rows, count}, {joints, count}, context_);
        i += count;
    }
}

StageSummary FrameStage::finish() {
    assert(ready());
    finished_ = true;
    return {processed_, segments_, latency_->quantile(0.5), latency_->quantile(0.99), latency_->max()};
}

}  // namespace kinedex::stream
