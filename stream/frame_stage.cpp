#include "kinedex/stream/frame_stage.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex::stream {

namespace {
[[noreturn]] void refuse(const std::string& what) {
    throw Error("frame stage: " + what);
}
bool within(double x, double lo, double hi) {
    return std::isfinite(x) && x >= lo && x <= hi;
}
}  // namespace

void validate(const FrameStageOptions& o) {
    if (!within(o.continuous_hz, 0, kMaxContinuousHz))
        refuse("continuous_hz " + std::to_string(o.continuous_hz) + " is not a rate from 0 to " +
               std::to_string(kMaxContinuousHz) + " Hz");
    if (!within(o.history_s, 0, kMaxHistorySeconds))
        refuse("history_s " + std::to_string(o.history_s) + " is not a time from 0 to " +
               std::to_string(kMaxHistorySeconds) + " s");
    if (o.gating != TemplateGating::exhaustive && o.gating != TemplateGating::keyframes)
        refuse("gating " + std::to_string(static_cast<int>(o.gating)) + " is no TemplateGating");
}

void validate(const StreamSetup& s) {
    const std::string name = s.name.empty() ? "the stream" : s.name;
    const auto& nodes = s.skeleton.nodes;
    if (nodes.empty()) refuse(name + ": the skeleton has no node");
    for (std::size_t i = 0; i < nodes.size(); ++i)
        if (i == 0 ? nodes[i].parent != -1 : nodes[i].parent < 0 || static_cast<std::size_t>(nodes[i].parent) >= i)
            refuse(name + ": skeleton node " + std::to_string(i) + " ('" + nodes[i].name + "') has parent " +
                   std::to_string(nodes[i].parent) + " (the root's is -1, every other's comes before it)");
    for (std::size_t j = 0; j < kJointCount; ++j)
        if (s.rig.node[j] < 0 || static_cast<std::size_t>(s.rig.node[j]) >= nodes.size())
            refuse(name + ": standard joint " + std::to_string(j) + " is mapped to node " +
                   std::to_string(s.rig.node[j]) + " of a skeleton of " + std::to_string(nodes.size()));
    if (!within(s.fps, 0, kMaxStreamFps) || s.fps == 0)
        refuse(name + ": fps " + std::to_string(s.fps) + " is not a rate above 0 and up to " +
               std::to_string(kMaxStreamFps));
    const BodyUnits& u = s.units;
    for (float x :
         {u.humerus_l, u.humerus_r, u.shoulder_width, u.hip_width, u.femur_l, u.femur_r, u.chest_length, u.body_length})
        if (!std::isfinite(x)) refuse(name + ": a body unit is not finite");
}

FrameStage::FrameStage(const std::vector<Pattern>& patterns, const FrameStageOptions& options)
    : patterns_(patterns), options_(options), tap_(options.pose_tap) {
    validate(options_);
}

void FrameStage::setup(const StreamSetup& s) {
    validate(s);
    kinematics_.emplace(s);
    context_ = kinematics_->make_context();
    tracker_.reset(s.units, s.fps);
    template_tracker_.reset(s.units, s.fps);
    direction_tracker_.reset(s.units, s.fps);
    segmenter_ = OnlineSegmenter{};
    own_set_ = std::make_unique<PatternSet>(patterns_, s.fps, options_.gating);
    set_ = own_set_.get();
    matching_ = &set_->matching_for(options_.performer);
    // A stage that may be handed other patterns computes the 39 whatever the first set needs
    // (unless options.history_templates39 said not to): a template in them swapped in later
    // finds them, their windows and hysteresis, warm.
    const double history_s = options_.history_s;
    const std::size_t kept = history_s > 0 ? static_cast<std::size_t>(std::ceil(history_s * s.fps)) : 0;
    track_templates_ = matching_->matcher.uses_templates() || (kept > 0 && options_.history_templates39);
    track_directions_ = matching_->matcher.uses_directions() || (kept > 0 && options_.history_templates39);
    track_segments_ = matching_->matcher.uses_segments();
    kept_frames_.reset(kept);
    kept_segments_.reset(kept * kSetCount);  // at most one event a set a frame
    if (tap_) tap_->setup(s.fps, options_.performer);
    latency_ = std::make_unique<LatencyHistogram>();
    processed_ = segments_ = filled_ = 0;
    last_index_ = -1;
    max_fill_ = static_cast<std::int64_t>(s.fps / 4);
    const double hz = options_.continuous_hz;
    continuous_every_ = hz > 0 ? std::max<std::int64_t>(1, std::llround(s.fps / hz)) : 0;
    finished_ = false;
}

const PatternSet& FrameStage::use(PatternSet& next) {
    assert(ready() && !finished_);
    // The history in the order the frames came: a frame's segment events, then its codes.
    PerformerMatching& matching = next.matching_for(options_.performer);
    OnlineMatcher& matcher = matching.matcher;
    std::int64_t s = 0;
    const bool segments_matter = matcher.uses_segments();
    for (std::int64_t i = 0; i < kept_frames_.size(); ++i) {
        const KeptFrame& f = kept_frames_[i];
        for (; s < kept_segments_.size() && kept_segments_[s].frame <= f.frame; ++s) {
            const KeptSegment& e = kept_segments_[s];
            if (segments_matter && e.frame == f.frame) matcher.on_segment(e.set, e.code, e.start, [](int) {});
        }
        matcher.push_templates(f.codes, f.frame, [](int, float) {});
    }
    const PatternSet& before = *set_;
    set_ = &next;
    matching_ = &matching;
    track_templates_ = track_templates_ || matcher.uses_templates();
    track_directions_ = track_directions_ || matcher.uses_directions();
    track_segments_ = matcher.uses_segments();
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
