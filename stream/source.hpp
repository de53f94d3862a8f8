// Where frames come from: a Source runs on its own thread and hands frames to a FramePort,
// choosing per call what happens when the pipeline is behind.
#pragma once
#include <cstdint>
#include <functional>
#include <span>
#include <stop_token>
#include <string>
#include <utility>
#include <vector>

#include "kinedex/stream/frame.hpp"
#include "kinedex/stream/source_fault.hpp"

namespace kinedex::stream {

// Where a source delivers frames, from the source's thread only. Every push stamps the
// frame's arrival time, runs forward kinematics on the calling thread, queues the joints
// and never allocates. Two policies, named by the call:
// - try_push (a live source: a suit, a tracker): never waits; when the pipeline is behind
//   the frame is dropped and counted.
// - push_wait (a replay): waits for room (back-pressure) and loses nothing, unless the
//   pipeline is stopping.
class FramePort {
public:
    static constexpr int kBlock = kFkLanes;
    virtual ~FramePort() = default;
    // false: dropped.
    virtual bool try_push(SkeletonFrame& frame) = 0;
    // false: the pipeline is stopping and the frame was not queued.
    virtual bool push_wait(SkeletonFrame& frame) = 0;
    // Up to kBlock frames at once, for a replay that has them together: the joints are
    // those of one push each (the kinematics of a block run in vector lanes). Returns how
    // many were queued.
    virtual int push_wait(std::span<SkeletonFrame> frames);
    // Up to kBlock frames whose values stay where they are until the stream ends (a file
    // replayed at full speed): rows[i] is frame first + i, channel_count values. The port
    // may leave some of their kinematics to the per-frame thread, which at full speed
    // otherwise waits for this one. Returns how many were queued.
    virtual int push_rows_wait(std::span<const float* const> rows, int channel_count, std::int64_t first);
};

// What a live source reports as it happens (rare, so it may allocate): a sender
// connected, went silent, resumed or went away, or sent what could not be read.
struct SourceEvent {
    std::string kind;    // connected, silent, resumed, disconnected, malformed
    std::string detail;  // for people: who, how many, what was wrong
    double t = 0;        // seconds since the source was opened
};
using SourceEventHandler = std::function<void(const SourceEvent&)>;

class Source {
public:
    virtual ~Source() = default;
    // Where events go, set before run(); called on the source's thread.
    void on_event(SourceEventHandler handler) { events_ = std::move(handler); }
    // The stream's attributes, agreed once before the first frame.
    virtual StreamSetup setup() = 0;
    // Delivers frames until the stream ends or `stop` is requested. Runs on its own
    // thread; an exception it throws stops the pipeline and is rethrown by Pipeline::run.
    virtual void run(FramePort& out, std::stop_token stop) = 0;
    // A live source's stream does not wait for the pipeline: the pipeline then drops (and
    // counts) triggers rather than holding up the per-frame stage. A replay loses nothing.
    virtual bool live() const = 0;
    // Counters of the source itself (device errors, reconnects, ...), for the summary.
    virtual std::vector<std::pair<std::string, std::int64_t>> counters() const { return {}; }
    // The most frequent reason among what was refused, for the summary (after run()).
    virtual SourceFault most_frequent_fault() const { return {}; }

    // Several performers in one stream (MVN characters, NatNet skeletons, Rokoko actors),
    // agreed once before the first frame like setup(): how many (1 to kMaxPerformers), each
    // one's attributes (its own skeleton; the rate is the stream's) and name. Each frame
    // says whose it is (SkeletonFrame::performer); each performer gets a per-frame stage of
    // its own, and its triggers and continuous outputs carry its name. One by default,
    // unnamed: setup()'s.
    virtual int performers() const { return 1; }
    virtual StreamSetup performer_setup(int performer) { return performer == 0 ? setup() : StreamSetup{}; }
    virtual std::string performer_name(int /*performer*/) const { return {}; }
    // The same name in room of its own (cut to kMaxPerformerNameBytes): what the sink thread
    // takes for a late performer once running. A source with late performers (performer_slots)
    // answers it without allocating; by default it copies performer_name.
    virtual PerformerName fixed_performer_name(int performer) const { return PerformerName(performer_name(performer)); }
    // Room for bodies first heard once the stream runs (up to kMaxPerformers in all): the
    // performers from performers() to performer_slots() - 1, each one's stage prepared
    // before the first frame with its performer_setup (which such a body's poses are made
    // to fit: the first performer's skeleton), so that taking one in allocates nothing. A
    // late performer's frames say its number; its performer_name may be asked on any thread
    // once its first frame was pushed, and is fixed from then on. None by default.
    virtual int performer_slots() const { return performers(); }

protected:
    void report(std::string kind, std::string detail, double t) const {
        if (events_) events_(SourceEvent{std::move(kind), std::move(detail), t});
    }

private:
    SourceEventHandler events_;
};

}  // namespace kinedex::stream
