// The per-frame stage: everything the pipeline does to a frame after its kinematics, on
// one thread and testable without threads. Stream attributes are agreed once (setup),
// then frames are pushed down (process), and finish() closes the stream, as in a PiPo
// chain. Once set up it neither allocates nor locks nor logs.
//
//   frames -> [deferred kinematics] -> 31 (and 39) features, four frames a vector lane
//          -> online segmenter -> segment-pattern bank (on segment events)
//          -> motion-template bank (every frame) -> MatchEvents to emit
#pragma once
#include <cassert>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "kinedex/core/runtime/direction_features.hpp"
#include "kinedex/core/runtime/template_features.hpp"
#include "kinedex/stream/clock.hpp"
#include "kinedex/stream/frame.hpp"
#include "kinedex/stream/latency_histogram.hpp"
#include "kinedex/stream/match_event.hpp"
#include "kinedex/stream/online_matcher.hpp"
#include "kinedex/stream/online_segmenter.hpp"
#include "kinedex/stream/pattern_set.hpp"
#include "kinedex/stream/pose_tap.hpp"
#include "kinedex/stream/stream_kinematics.hpp"

namespace kinedex::stream {

// What the stage counted over the stream.
struct StageSummary {
    std::int64_t frames = 0, segments = 0;
    double latency_p50_us = 0, latency_p99_us = 0, latency_max_us = 0;  // frame arrival -> processed
};

// How a stage runs, fixed when it is made and checked then (validate), as ozz's builders
// check what they are given before they build.
struct FrameStageOptions {
    // > 0: every pattern's progress is emitted at about this rate of the stream's frames
    // (Progress events, then ProgressEnd); 0: none.
    double continuous_hz = 0;
    // Keep the last this many seconds of the stream's features, so that a pattern set
    // swapped in (FrameStage::use) is fed them first and takes over where the one before it
    // was; 0: no history.
    double history_s = 0;
    // With a history: compute the 39 features (and the 51's twelve more) whatever the first
    // set needs, so that a template in them swapped in later finds them (their windows and
    // hysteresis) warm;
    // without it such a template starts cold, and the stream pays for the 39 only when a set
    // needs them.
    bool history_templates39 = true;
    // The templates' DTW gated by their keyframes, or exhaustive (the default).
    TemplateGating gating = TemplateGating::exhaustive;
    // Poses offered to a viewer (PoseTap::wants); none when null.
    PoseTap* pose_tap = nullptr;
    // Whose frames the stage matches when a stream carries several performers
    // (Source::performers): its events say so.
    std::int32_t performer = 0;
};
// The limits the options are checked against.
inline constexpr double kMaxContinuousHz = 1000;   // above any stream's rate
inline constexpr double kMaxHistorySeconds = 600;  // the kept history is allocated at setup
// Throws Error naming the first option out of range: a rate or a history that is negative,
// not finite or above its limit, a gating that is none of TemplateGating's.
void validate(const FrameStageOptions& options);
// Throws Error naming what makes `setup` no stream the kinematics plans can run: no
// skeleton node, a parent that is not before its child, a standard joint mapped to no node
// of the skeleton, a rate that is not finite and positive (up to kMaxStreamFps), body units
// that are not finite.
inline constexpr double kMaxStreamFps = 10000;
void validate(const StreamSetup& setup);

class FrameStage {
public:
    // The patterns (and options.pose_tap) must outlive the stage. Throws Error naming the
    // option that is out of range (validate).
    explicit FrameStage(const std::vector<Pattern>& patterns, const FrameStageOptions& options = {});
    const FrameStageOptions& options() const { return options_; }
    TemplateGating gating() const { return options_.gating; }
    // Agrees the stream's attributes: the kinematics plan, the feature trackers and both
    // pattern banks are built (and every buffer allocated) here. Throws Error when the
    // attributes are not a stream (validate).
    void setup(const StreamSetup& setup);
    bool ready() const { return set_ != nullptr; }
    // The stream's kinematics plan (shared with the source's thread, which has its own
    // context), the template bank (for the sinks' fan-out).
    const StreamKinematics& kinematics() const { return *kinematics_; }
    const PatternBank& bank() const { return matching_->matcher.bank(); }
    // The pattern set in use: the stage's own (built at setup) until use() replaces it.
    const PatternSet& pattern_set() const { return *set_; }

    // Between frames: the stage matches with `next` from the next frame on (it must outlive
    // the stage, or the next use), with the matching of its performer (options.performer;
    // PatternSet::matching_for), which no other stage uses. That matching is first fed the
    // kept history (options.history_s),
    // its fires ignored (they are in the past), so that a match under way for a pattern in
    // both sets goes on: from then on `next` decides as it would had it run from the start,
    // whenever each of its templates' matches began within the history (exact for every
    // match shorter than it). Costs the history's frames through `next`, once; no
    // allocation, no lock. Returns the set it replaced.
    const PatternSet& use(PatternSet& next);
    // The frame number the stage expects next.
    std::int64_t next_frame() const { return last_index_ + 1; }

    // Frames in stream order. Deferred frames get their joints here, in place. Calls
    // emit(const MatchEvent&) for each template or segment pattern that fires, and a
    // FrameEnd after every frame that had any. A frame number the source skipped (a frame
    // lost on the way) repeats the pose before, up to a quarter of a second, so that the
    // features' windows and the templates' columns keep the stream's time. No allocation.
    template <class Emit>
    void process(std::span<QueuedFrame> frames, Emit&& emit);

    // The end of the stream: what was counted. No frame may follow.
    StageSummary finish();

private:
    void resolve_deferred(std::span<QueuedFrame> frames);
    template <class Emit>
    void process_run(std::span<QueuedFrame> frames, Emit& emit);
    template <class Emit>
    void process_pose(const PoseFrame& f, const FrameCodes& codes, Emit& emit);

    template <class Emit>
    void emit_progress(std::int64_t frame, Emit& emit);

    // The last `capacity` items pushed, oldest first (an empty ring keeps nothing).
    template <class T>
    struct Ring {
        std::vector<T> slots;
        std::int64_t pushed = 0;  // ever
        void reset(std::size_t capacity) { slots.assign(capacity, T{}), pushed = 0; }
        bool keeps() const { return !slots.empty(); }
        void push(const T& v) { slots[static_cast<std::size_t>(pushed++ % std::ssize(slots))] = v; }
        std::int64_t size() const { return std::min<std::int64_t>(pushed, std::ssize(slots)); }
        const T& operator[](std::int64_t i) const {
            return slots[static_cast<std::size_t>((pushed - size() + i) % std::ssize(slots))];
        }
    };
    // The kept history (options.history_s): the last frames' pattern codes, and the segment
    // events raised on them.
    struct KeptFrame {
        std::int64_t frame = 0;
        PatternFrame codes;
    };
    struct KeptSegment {
        std::int64_t frame = 0;  // the frame that raised it
        FeatureSet set{};
        FeatureCode code = 0;
        std::int64_t start = 0;
    };

    const std::vector<Pattern>& patterns_;
    FrameStageOptions options_;
    PoseTap* tap_ = nullptr;             // options_.pose_tap
    std::int64_t continuous_every_ = 0;  // frames between progress ticks (0: none)
    std::unique_ptr<PatternSet> own_set_;
    PatternSet* set_ = nullptr;              // in use
    PerformerMatching* matching_ = nullptr;  // set_'s for this stage's performer
    Ring<KeptFrame> kept_frames_;
    Ring<KeptSegment> kept_segments_;
    std::optional<StreamKinematics> kinematics_;
    StreamKinematics::Context context_;
    FeatureTracker tracker_;
    TemplateFeatureTracker template_tracker_;    // the 39 cost about what the 31 do: run only for patterns in them
    DirectionFeatureTracker direction_tracker_;  // the 51's twelve beyond the 39: only for patterns in them
    OnlineSegmenter segmenter_;
    std::unique_ptr<LatencyHistogram> latency_;
    bool track_templates_ = false, track_directions_ = false, track_segments_ = false, finished_ = false;
    std::int64_t processed_ = 0, segments_ = 0, filled_ = 0;
    std::int64_t last_index_ = -1, max_fill_ = 0;
    PoseFrame last_pose_;
};

template <class Emit>
void FrameStage::process(std::span<QueuedFrame> frames, Emit&& emit) {
    assert(ready() && !finished_);
    resolve_deferred(frames);
    // Runs of consecutive frame numbers; a short gap before a frame is filled first.
    std::size_t begin = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const std::int64_t index = std::get<PoseFrame>(frames[i]).index;
        const std::int64_t before = i > begin ? std::get<PoseFrame>(frames[i - 1]).index : last_index_;
        if (last_index_ < 0 || index <= before + 1) continue;
        process_run(frames.subspan(begin, i - begin), emit);
        begin = i;
        if (index - last_index_ - 1 > max_fill_) continue;  // an interruption, not a loss
        PoseFrame filler = last_pose_;
        filler.arrival_ns = std::get<PoseFrame>(frames[i]).arrival_ns;
        for (std::int64_t missing = last_index_ + 1; missing < index; ++missing) {
            filler.index = missing;
            process_pose(filler, tracker_.step(filler.joints.data()), emit);
            ++filled_;
        }
    }
    process_run(frames.subspan(begin), emit);
}

template <class Emit>
void FrameStage::process_run(std::span<QueuedFrame> frames, Emit& emit) {
    // Frames that are here together go four at a time (one per vector lane, the same
    // codes as one at a time).
    for (std::size_t i = 0; i < frames.size(); i += FeatureTracker::kBlock) {
        const int count = static_cast<int>(std::min<std::size_t>(FeatureTracker::kBlock, frames.size() - i));
        const PoseFrame* poses[FeatureTracker::kBlock];
        const Vec3* joints[FeatureTracker::kBlock];
        FrameCodes codes[FeatureTracker::kBlock];
        for (int l = 0; l < count; ++l) {
            poses[l] = &std::get<PoseFrame>(frames[i + l]);
            joints[l] = poses[l]->joints.data();
        }
        if (count == 1)
            codes[0] = tracker_.step(joints[0]);
        else
            tracker_.step_block(joints, count, codes);
        for (int l = 0; l < count; ++l) process_pose(*poses[l], codes[l], emit);
        processed_ += count;
    }
}

template <class Emit>
void FrameStage::process_pose(const PoseFrame& f, const FrameCodes& codes, Emit& emit) {
    bool any = false;
    segmenter_.push(codes, f.index, [&](const SegmentEvent& s) {
        ++segments_;
        if (kept_segments_.keeps()) kept_segments_.push({f.index, s.set, s.code, s.start});
        if (!track_segments_) return;
        matching_->matcher.on_segment(s.set, s.code, s.start, [&](int pattern) {
            emit(MatchEvent{SegmentPatternFired{pattern, f.index, f.arrival_ns, options_.performer}});
            any = true;
        });
    });
    const PatternFrame pattern_codes{combined_code(codes),
                                     track_templates_ ? template_tracker_.step(f.joints.data()) : 0,
                                     track_directions_ ? direction_tracker_.step(f.joints.data()) : 0u};
    matching_->matcher.push_templates(pattern_codes, f.index, [&](int t, float score) {
        emit(MatchEvent{TemplateFired{t, f.index, f.arrival_ns, score, options_.performer}});
        any = true;
    });
    if (any) emit(MatchEvent{FrameEnd{f.index, options_.performer}});
    if (kept_frames_.keeps()) kept_frames_.push({f.index, pattern_codes});
    if (tap_ && tap_->wants(f.index, f.arrival_ns, options_.performer))
        tap_->offer(f.index, f.arrival_ns, f.joints, codes, options_.performer);
    if (continuous_every_ > 0 && f.index % continuous_every_ == 0) emit_progress(f.index, emit);
    last_index_ = f.index;
    last_pose_.joints = f.joints;
    latency_->add(static_cast<double>(now_ns() - f.arrival_ns) / 1000.0);
}

template <class Emit>
void FrameStage::emit_progress(std::int64_t frame, Emit& emit) {
    const PatternBank& bank = matching_->matcher.bank();
    // Only matches under way: the others are 0 (ContinuousCollector starts each tick so).
    for (int t : bank.running_templates()) {
        const MatchProgress p = bank.progress(t);
        if (p.progress > 0) emit(MatchEvent{Progress{t, false, p.progress, p.distance, frame, options_.performer}});
    }
    if (!set_->segment_patterns.empty()) {
        std::vector<float>& progress = matching_->segment_progress;
        matching_->matcher.segment_bank().progress(progress);
        for (int i : set_->segment_patterns)
            if (const float done = progress[static_cast<std::size_t>(i)]; done > 0)
                emit(MatchEvent{Progress{i, true, done, 0.0f, frame, options_.performer}});
    }
    emit(MatchEvent{ProgressEnd{frame, options_.performer}});
}

}  // namespace kinedex::stream
