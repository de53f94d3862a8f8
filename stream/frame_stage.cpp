#include "kinedex/stream/frame_stage.hpp"

#include <algorithm>
#include <cmath>

namespace kinedex::stream {

void FrameStage::setup(const StreamSetup& s) {
    kinematics_.emplace(s);
    context_ = kinematics_->make_context();
    tracker_.reset(s.units, s.fps);
    template_tracker_.reset(s.units, s.fps);
    segmenter_ = OnlineSegmenter{};
    matcher_ = std::make_unique<OnlineMatcher>(patterns_, s.fps);
    track_templates_ = matcher_->uses_templates();
    track_segments_ = matcher_->uses_segments();
    latency_ = std::make_unique<LatencyHistogram>();
    processed_ = segments_ = filled_ = 0;
    last_index_ = -1;
    max_fill_ = static_cast<std::int64_t>(s.fps / 4);
    continuous_every_ = continuous_hz_ > 0 ? std::max<std::int64_t>(1, std::llround(s.fps / continuous_hz_)) : 0;
    segment_patterns_.clear();
    for (std::size_t i = 0; i < patterns_.size(); ++i)
        if (patterns_[i].segment_pattern()) segment_patterns_.push_back(static_cast<int>(i));
    segment_progress_.assign(patterns_.size(), 0.0f);
    finished_ = false;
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
