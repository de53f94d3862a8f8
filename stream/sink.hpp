// Where triggers go: sinks run on the pipeline's sink thread (the thread that called
// Pipeline::run), never on the per-frame thread.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/stream/frame.hpp"
#include "kinedex/stream/source_fault.hpp"

namespace kinedex::stream {

struct Summary {
    std::int64_t frames = 0, triggers = 0, dropped = 0, segments = 0;
    double seconds = 0, frames_per_s = 0;
    double latency_p50_us = 0, latency_p99_us = 0, latency_max_us = 0;  // frame arrival -> processed
    // Frame arrival -> the trigger handed to the sinks.
    double trigger_latency_p50_us = 0, trigger_latency_p99_us = 0, trigger_latency_max_us = 0;
    std::vector<std::pair<std::string, std::int64_t>> source_counters;
    SourceFault source_fault;  // what the source refused most often (count 0: nothing)
    // Continuous outputs' events left out of a live stream's full event ring (triggers first).
    std::int64_t continuous_dropped = 0;
    std::int64_t swaps = 0;  // pattern sets swapped in while the stream ran
};

// Continuous outputs (PipelineOptions::continuous_hz), per pattern: how far a match under
// way has come (0 to 1: of a template's columns, or a segment pattern's elements), its
// distance so far over the pattern's threshold (0 to 1; a segment pattern's chain is exact:
// 0 while one is under way, 1 without), and whether a gesture is on (progress >= kOnProgress).
struct PatternProgress {
    float progress = 0, distance = 1;
    bool on = false;
};
inline constexpr float kOnProgress = 0.5f;
struct Continuous {
    std::int64_t frame = 0;
    double t = 0;                               // seconds in the stream
    std::span<const PatternProgress> patterns;  // in the pipeline's pattern order
    std::string_view performer;                 // as Trigger::performer
    std::int32_t performer_index = 0;           // likewise
};

class Sink {
public:
    virtual ~Sink() = default;
    // One trigger, in frame order and pattern order within a frame; latency_us: arrival to
    // now. An exception stops the pipeline and is rethrown by Pipeline::run.
    virtual void trigger(const Trigger& t, const Pattern& p, double latency_us) = 0;
    // The continuous outputs at a tick, after the triggers of the same frame; patterns: the
    // pipeline's. On the sink thread, like trigger().
    virtual void continuous(const Continuous&, std::span<const Pattern>) {}
    // The pipeline's patterns from now on (Pipeline::swap_patterns): the triggers and ticks
    // that follow index these. On the sink thread.
    virtual void patterns_changed(std::span<const Pattern>) {}
    // Outputs that hold a value go back to rest now (a MIDI CC to 0): a show disarmed.
    // Never while trigger, continuous or patterns_changed runs (the caller keeps them
    // apart: ArmedSinks calls it under its lock).
    virtual void rest() {}
    virtual void finish(const Summary&) {}
};

}  // namespace kinedex::stream
