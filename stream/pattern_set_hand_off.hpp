// The pattern sets of one pipeline run on their way between three threads, as
// readerwriterqueue documents each member by the thread that may call it:
//   a caller's thread (Pipeline::swap_patterns)  post():   a built set in, the sets no
//                                                          thread uses any more freed
//   the per-frame thread, between frames         take():   the posted set, to use from the
//                                                          next frame on
//   the sink thread, at each PatternsSwapped     arrive(): the set the events after it
//                                                          come from; the one before retired
// A set is owned here from post() to its freeing, and travels by pointer only inside this
// type (post -> take through one atomic slot, take -> arrive through a single-producer
// single-consumer ring, in the order taken). The events tell the sink thread only that a
// set was taken (PatternsSwapped); which one, it asks arrive().
//
// Several performers: one set carries every performer's matching (PatternSet::matchings).
// The per-frame thread takes it once and hands it to every performer's stage between the
// same two batches (each stage runs its own matching only), then tells the sink thread by
// one event; the sink thread arrives once, for every performer's events after it.
//
// Generations: the run's first set (the stage's own, not owned here) is 0, each posted set
// the next number. Sets are taken and arrive in increasing generations, so once the sink
// thread has arrived at generation g no thread uses a set below g: post() frees those. A
// set posted and replaced by another before it was taken was never seen by another
// thread: post() frees it at once.
#pragma once
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "kinedex/stream/pattern_set.hpp"

namespace kinedex::stream {

class PatternSetHandOff {
public:
    // Sets taken and not yet arrived at that can be under way at once: take() waits
    // (returns null) beyond them. Allocates here (the ring).
    explicit PatternSetHandOff(std::size_t in_flight = 8) : taken_(in_flight) {}
    PatternSetHandOff(const PatternSetHandOff&) = delete;
    PatternSetHandOff& operator=(const PatternSetHandOff&) = delete;
    // After the run's threads have ended: frees every set still owned.
    ~PatternSetHandOff() = default;

    // Caller's thread, one caller at a time (the pipeline's swap mutex), never the
    // per-frame or sink thread. Allocates (the list of owned sets) and frees: the set
    // posted before and not taken, and the sets the sink thread has moved past. From the
    // next take() on, `next` is the per-frame thread's to take.
    void post(std::unique_ptr<PatternSet> next);

    // Per-frame thread, between frames. No allocation, no lock, no wait: the set posted
    // since the last take (null when there is none, or while in_flight sets are taken and
    // not yet arrived at). The caller uses it from its next frame on and then tells the
    // sink thread by an event (PatternsSwapped), one for each set taken, in order.
    PatternSet* take();
    // Per-frame thread: whether a set is posted and not taken (one relaxed load, a hint
    // to look before take(): a post() may come or be replaced meanwhile).
    bool posted() const { return posted_.load(std::memory_order_relaxed) != nullptr; }

    // Sink thread, at each PatternsSwapped, in order, once it has delivered the events
    // before it. No allocation, no lock, no wait: the set the events after it come from.
    // The set before it is retired (post() may free it): the sink thread must not touch it
    // again. Precondition: a set was taken and not arrived at (the event says so).
    const PatternSet& arrive();

    // Any thread: the sets the per-frame thread has taken so far.
    std::int64_t taken() const { return taken_count_.load(std::memory_order_acquire); }

private:
    // Caller's thread only: every set posted and not yet freed, in generation order (the
    // one in posted_ among them).
    std::vector<std::unique_ptr<PatternSet>> owned_;
    std::int64_t generations_ = 0;  // caller's thread only: the last posted set's
    // Caller -> per-frame thread: the set posted and not yet taken.
    std::atomic<PatternSet*> posted_{nullptr};
    // Per-frame -> sink thread: the sets taken, in order.
    boost::lockfree::spsc_queue<PatternSet*> taken_;
    std::atomic<std::int64_t> taken_count_{0};
    // Written by the sink thread (release), read by the caller's (acquire): the generation
    // of the set its events come from now; every set below it is retired.
    std::atomic<std::int64_t> arrived_{0};
};

}  // namespace kinedex::stream
