// The live pipeline: a source thread -> the per-frame stage's thread -> the sinks (on the
// calling thread), joined by bounded lock-free single-producer single-consumer queues.
// The C++ embedding API: implement a Source (and Sinks), hand them to a Pipeline with the
// patterns, and run it (docs/embedding.md, examples/).
#pragma once
#include <cstddef>
#include <memory>
#include <mutex>
#include <stop_token>
#include <vector>

#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/stream/clock.hpp"
#include "kinedex/stream/pattern_set.hpp"
#include "kinedex/stream/pose_tap.hpp"
#include "kinedex/stream/sink.hpp"
#include "kinedex/stream/source.hpp"

namespace kinedex::stream {

struct PipelineOptions {
    std::size_t frame_queue = 1024;    // frames between source and per-frame stage
    std::size_t trigger_queue = 4096;  // events between per-frame stage and sinks
    // How the per-frame thread waits for frames and the sink thread for events: asleep on
    // a futex until the thread before it rings (false, the default: no core kept busy, on
    // a performer's laptop that also runs the show software), or polling (true: the
    // lowest latency, a core busy per polling thread while the stream runs, as real-time
    // audio threads do; `--low-latency`). The wake-up's cost against polling's is measured
    // in bench_live_input (docs/design.md, "Waiting").
    bool poll = false;
    bool sink_poll = false;
    // Continuous outputs (Sink::continuous): every pattern's progress, at about this rate
    // of the stream's frames; 0: none.
    double continuous_hz = 0;
    // Patterns may be swapped while the stream runs (swap_patterns): each performer's
    // per-frame stage then keeps this many seconds of its features to feed a new set first;
    // 0: no swapping.
    double swap_history_s = 0;
    // With swapping: the 39 features computed from the start (FrameStageOptions::history_templates39), for
    // sets in them swapped in later; false when only the 31 will be (a cost saved per frame).
    bool swap_templates39 = true;
    // A viewer's poses (PoseTap), offered by the per-frame thread; it must outlive the run.
    PoseTap* pose_tap = nullptr;
    // The templates' DTW everywhere a match can begin (exhaustive), or only where their
    // keyframe chains are alive (core/runtime/keyframe_gate.hpp); `search` must be told the
    // same for its hits to be the triggers.
    TemplateGating gating = TemplateGating::exhaustive;
};

struct PipelineRun;

class Pipeline {
public:
    // The sinks must outlive the pipeline; it owns the patterns.
    Pipeline(std::vector<Pattern> patterns, std::vector<Sink*> sinks, PipelineOptions options = {});
    // Runs the source to its end (or until `stop` is requested: what was queued is still
    // processed and delivered), then returns the summary (also handed to every sink). An
    // exception on any thread (the source's, the per-frame stage's, a sink's) stops the
    // others at once and is rethrown here, after every thread has ended. One run at a time.
    Summary run(Source& source, std::stop_token stop = {});
    // The patterns the pipeline was made with (a swap does not change them).
    const std::vector<Pattern>& patterns() const { return patterns_; }

    // Any thread, while run() runs with options.swap_history_s > 0: the stream goes on with
    // these patterns instead, without stopping, for every performer of the source. Their
    // matchers (one per performer, PatternSet) are built here, on the calling thread; the
    // per-frame thread takes them between frames (no lock, no allocation there), feeds each
    // performer's its own kept history first (FrameStage::use), and the sinks see the new
    // patterns from the frame it takes over (Sink::patterns_changed), every performer's
    // events before it being the patterns' before. A second swap before the first
    // was taken replaces it. Returns false when no run is under way (or swapping is off).
    bool swap_patterns(std::vector<Pattern> patterns);
    // Swaps the per-frame thread has taken so far in this run.
    std::int64_t swaps() const;

private:
    std::vector<Pattern> patterns_;
    std::vector<Sink*> sinks_;
    PipelineOptions options_;
    mutable std::mutex swap_mutex_;   // callers of swap_patterns and run()'s start and end, never a run's threads
    PipelineRun* running_ = nullptr;  // its PatternSetHandOff owns the sets swapped in
};

}  // namespace kinedex::stream
