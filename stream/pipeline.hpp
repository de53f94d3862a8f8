// The live pipeline: source thread -> per-frame stage -> sinks, joined by bounded
// lock-free single-producer single-consumer queues. The C++ embedding API: implement a
// Source (and Sinks), hand them to a Pipeline with the patterns, and run it.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/runtime/pattern.hpp"
#include "stream/frame.hpp"

namespace kinedex::stream {

// Where a source delivers frames. push() stamps the frame's arrival time in place, runs
// forward kinematics on the calling (source) thread, queues the joints and never
// allocates; it returns false when a live source's frame was dropped because the
// pipeline is behind.
class FramePort {
public:
    static constexpr int kBlock = kFkLanes;
    virtual ~FramePort() = default;
    virtual bool push(SkeletonFrame& frame) = 0;
    // Up to kBlock frames at once, for a source that has them together (a replay at full
    // speed): the joints are those of one push each (the kinematics of a block run in
    // vector lanes). Returns how many were queued.
    virtual int push_block(SkeletonFrame* frames, int count) {
        int queued = 0;
        for (int i = 0; i < count; ++i) queued += push(frames[i]) ? 1 : 0;
        return queued;
    }
    // Up to kBlock frames whose channel values stay where they are until the stream ends
    // (a file replayed at full speed): rows[i] is frame first + i, channel_count values.
    // The port may leave some of their kinematics to the per-frame thread, which at full
    // speed otherwise waits for this one. Returns how many were queued.
    virtual int push_rows(const float* const* rows, int channel_count, std::int64_t first, int count);
};

class Source {
public:
    virtual ~Source() = default;
    // The stream's attributes, agreed once before the first frame.
    virtual StreamSetup setup() = 0;
    // Delivers frames until the stream ends or `stop` is set. Runs on its own thread.
    virtual void run(FramePort& out, const std::atomic<bool>& stop) = 0;
    // A live source never waits for the pipeline: when the queue is full it drops (and the
    // pipeline counts). A replay waits instead and loses nothing.
    virtual bool live() const = 0;
    // Counters of the source itself (device errors, reconnects, ...), for the summary.
    virtual std::vector<std::pair<std::string, std::int64_t>> counters() const { return {}; }
};

struct Summary {
    std::int64_t frames = 0, triggers = 0, dropped = 0, segments = 0;
    double seconds = 0, frames_per_s = 0;
    double latency_p50_us = 0, latency_p99_us = 0, latency_max_us = 0;  // frame arrival -> processed
    // Frame arrival -> the trigger handed to the sinks.
    double trigger_latency_p50_us = 0, trigger_latency_p99_us = 0, trigger_latency_max_us = 0;
    std::vector<std::pair<std::string, std::int64_t>> source_counters;
};

class Sink {
public:
    virtual ~Sink() = default;
    // On the sink thread, never on the per-frame thread; latency_us: arrival -> now.
    virtual void trigger(const Trigger& t, const Pattern& p, double latency_us) = 0;
    virtual void finish(const Summary&) {}
};

struct PipelineOptions {
    std::size_t frame_queue = 1024;    // frames between source and per-frame stage
    std::size_t trigger_queue = 4096;  // triggers between per-frame stage and sinks
    // The per-frame thread polls its queue (yielding) instead of sleeping on it: a timer
    // wake-up costs up to a millisecond, a poll a few microseconds. It keeps its core busy
    // while the stream runs, as real-time audio threads do; false: nap. (The sink thread
    // polls as well unless sink_poll is false.)
    bool poll = true;
    // The sink thread polls for triggers (the lowest trigger latency, a core kept busy), or
    // sleeps until the per-frame stage posts one (a wake-up measured about 100 us here):
    // for replays at full speed, where both cores are better spent on frames.
    bool sink_poll = true;
};

class Pipeline {
public:
    Pipeline(std::vector<Pattern> patterns, std::vector<Sink*> sinks, PipelineOptions options = {});
    ~Pipeline();
    // Runs the source to its end (or until `stop`), drains, and returns the summary.
    Summary run(Source& source, const std::atomic<bool>& stop);
    const std::vector<Pattern>& patterns() const { return patterns_; }

private:
    std::vector<Pattern> patterns_;
    std::vector<Sink*> sinks_;
    PipelineOptions options_;
};

std::int64_t now_ns();

}  // namespace kinedex::stream
