#include "kinedex/stream/pipeline.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/stream/continuous.hpp"
#include "kinedex/stream/event_outlet.hpp"
#include "kinedex/stream/frame_stage.hpp"
#include "kinedex/stream/pattern_set_hand_off.hpp"
#include "kinedex/stream/performer_batch.hpp"
#include "kinedex/stream/queue_port.hpp"
#include "kinedex/stream/trigger_fanout.hpp"
#include "kinedex/stream/wait.hpp"

namespace kinedex::stream {

// Frames the per-frame thread takes from the ring at once (whatever is there, up to this),
// into its own buffer: the ring's read index, which the source reads on every push, then
// changes once a batch, and the source refills the freed slots while this thread works.
constexpr std::size_t kBatch = 32;

// The first exception thrown on any of a run's threads. Recording it requests the run's
// stop, so that the other threads end too; it is rethrown once they have.
class FirstFailure {
public:
    template <class Body>
    void guard(std::stop_source& halt, Body&& body) noexcept {
        try {
            body();
        } catch (...) {
            if (!claimed_.exchange(true)) error_ = std::current_exception();
            failed_.store(true, std::memory_order_release);
            halt.request_stop();
        }
    }
    bool failed() const { return failed_.load(std::memory_order_acquire); }
    // Set once a thread has failed (for a wait to give up on).
    const std::atomic<bool>& failed_flag() const { return failed_; }
    void rethrow() const {  // after the threads have ended
        if (error_) std::rethrow_exception(error_);
    }

private:
    std::atomic<bool> claimed_{false}, failed_{false};
    std::exception_ptr error_;
};

namespace {

// The source's performers (Source::performers) and the room for late ones
// (Source::performer_slots): each one's attributes, and the names of those known now.
struct PerformerSetups {
    std::vector<StreamSetup> setups;   // every slot's
    std::vector<PerformerName> names;  // every slot's; a late performer's once it is heard
    int known = 1;                     // performers at the start
};

PerformerSetups performer_setups(Source& source) {
    const int n = source.performers(), slots = source.performer_slots();
    if (n < 1 || n > kMaxPerformers)
        throw Error("the source carries " + std::to_string(n) + " performers; a stream takes 1 to " +
                    std::to_string(kMaxPerformers));
    if (slots < n || slots > kMaxPerformers)
        throw Error("the source keeps room for " + std::to_string(slots) + " performers (" + std::to_string(n) +
                    " known); a stream takes up to " + std::to_string(kMaxPerformers));
    PerformerSetups p;
    p.known = n;
    for (int k = 0; k < slots; ++k) {
        p.setups.push_back(source.performer_setup(k));
        p.names.push_back(k < n ? PerformerName(source.performer_name(k)) : PerformerName());
    }
    return p;
}

}  // namespace

// What a run's three threads share; everything allocated before the first frame.
struct PipelineRun {
    PipelineRun(const std::vector<Pattern>& patterns, PerformerSetups performers, const PipelineOptions& options,
                bool live)
        : setup(performers.setups.front()),
          names(std::move(performers.names)),
          known(performers.known),
          frames(options.frame_queue),
          events(options.trigger_queue),
          stage(patterns, stage_options(options, options.pose_tap)) {
        stage.setup(setup);
        kinematics.push_back(&stage.kinematics());
        for (const StreamSetup& s : performers.setups) fps.push_back(s.fps);
        // The other performers' stages (and the late ones', ready for their first frame): the
        // same patterns, state of their own, each its own history for a swap; the viewer sees
        // every one (PoseSample::performer).
        for (std::size_t k = 1; k < performers.setups.size(); ++k) {
            FrameStageOptions o = stage_options(options, options.pose_tap);
            o.performer = static_cast<std::int32_t>(k);
            others.push_back(std::make_unique<FrameStage>(patterns, o));
            others.back()->setup(performers.setups[k]);
            kinematics.push_back(&others.back()->kinematics());
        }
        outlet.emplace(events, doorbell, live, failure.failed_flag(), stage.bank().membership());
    }
    static FrameStageOptions stage_options(const PipelineOptions& options, PoseTap* tap) {
        return {.continuous_hz = options.continuous_hz,
                .history_s = options.swap_history_s,
                .history_templates39 = options.swap_templates39,
                .gating = options.gating,
                .pose_tap = tap};
    }
    int performers() const { return 1 + static_cast<int>(others.size()); }
    FrameStage& stage_of(int performer) { return performer == 0 ? stage : *others[performer - 1]; }

    StreamSetup setup;  // performer 0's
    // Every slot's name: the sink thread's (a late performer's filled in at its first event,
    // copied in its own room: no allocation).
    std::vector<PerformerName> names;
    int known = 1;            // performers known at the start; those after are late
    std::vector<double> fps;  // each performer's rate; for the pattern sets swapped in
    FrameQueue frames;
    EventRing events;
    PatternSetHandOff sets;                           // the sets swapped in (before the stage, which uses them)
    FrameStage stage;                                 // performer 0's
    std::vector<std::unique_ptr<FrameStage>> others;  // performer 1's on
    std::vector<const StreamKinematics*> kinematics;  // each performer's, for the source's port
    PerformerRuns<kBatch> runs;                       // the per-frame thread's, with several performers
    std::array<QueuedFrame, kBatch> batch;            // the per-frame thread's
    std::stop_source halt;                            // the caller's stop, or a failure
    FirstFailure failure;
    Doorbell doorbell;    // events posted for the sinks
    Doorbell frame_bell;  // frames queued for the per-frame thread
    std::atomic<bool> source_done{false}, stage_done{false};
    std::optional<EventOutlet> outlet;  // the per-frame thread's; made once the first set is
};

namespace {

// Several performers: each one's frames of the batch through its own stage. No allocation.
// A batch of one performer's frames alone (a stream of one body with room for late ones,
// or bodies sent a batch apart) goes to its stage as it is, without being split (a copy of
// every frame).
void process_performers(PipelineRun& r, std::span<QueuedFrame> batch, EventOutlet& emit) {
    const int first = performer_of(batch.front());
    if (std::all_of(batch.begin() + 1, batch.end(), [&](const QueuedFrame& f) { return performer_of(f) == first; }))
        return r.stage_of(first).process(batch, emit);
    r.runs.split(batch, r.performers());
    for (int k = 0; k < r.performers(); ++k) {
        const std::span<QueuedFrame> frames = r.runs.run(k);
        if (frames.empty()) continue;
        r.stage_of(k).process(frames, emit);  // its events say whose (FrameStageOptions::performer)
    }
}

// The per-frame thread: frames from the ring through the stage, events into the event
// ring (EventOutlet: a live stream drops and counts, a replay waits). No allocation, no
// lock, no logging.
void run_stage(PipelineRun& r, bool poll) {
    EventOutlet& emit = *r.outlet;
    int polls = 0;
    SpinThenSleep spin;
    while (!r.failure.failed()) {
        const std::uint32_t seen = r.frame_bell.seen();  // before looking: a frame queued after it rings
        // A pattern set posted by swap_patterns, taken between frames once the event ring has
        // room for the event that tells the sinks (so that it is never dropped).
        if (r.sets.posted() && r.events.write_available() > 0)
            if (PatternSet* next = r.sets.take()) {
                // Every performer's stage, each with its own matching of the set, fed its own
                // history: all of them from their next frame on.
                for (int k = 0; k < r.performers(); ++k) r.stage_of(k).use(*next);
                emit.use(next->membership());
                r.events.push(MatchEvent{PatternsSwapped{r.stage.next_frame()}});
                r.doorbell.ring();
            }
        if (const std::size_t n = r.frames.pop(r.batch.data(), r.batch.size())) {
            if (r.others.empty())
                r.stage.process(std::span(r.batch.data(), n), emit);
            else
                process_performers(r, std::span(r.batch.data(), n), emit);
            polls = 0;
            spin.reset();
            continue;
        }
        if (r.source_done.load(std::memory_order_acquire) && r.frames.read_available() == 0) break;
        if (poll)
            idle(true, polls);
        else if (!spin.spin())
            r.frame_bell.sleep(seen, [&] {
                return r.frames.read_available() == 0 && !r.source_done.load(std::memory_order_acquire) &&
                       !r.failure.failed();
            });
    }
}

struct SinkCounts {
    std::int64_t triggers = 0;
    double p50_us = 0, p99_us = 0, max_us = 0;  // frame arrival -> the trigger handed to the sinks
};

// The sink thread: events expanded to one trigger per pattern (TriggerFanOut) and handed to
// every sink, until the stage has ended and its ring is empty.
SinkCounts run_sinks(PipelineRun& r, Source& source, const std::vector<Sink*>& sinks, bool poll) {
    SinkCounts counts;
    // Events carry their performer's name once the stream has several (a late performer
    // names the first one's too, from its first event on).
    bool several = r.known > 1;
    std::vector<bool> heard(static_cast<std::size_t>(r.performers()), false);
    for (int k = 0; k < r.known; ++k) heard[static_cast<std::size_t>(k)] = true;
    auto name_of = [&](int k) -> std::string_view {
        return several ? r.names[static_cast<std::size_t>(k)].view() : std::string_view();
    };
    // Each performer's fan-out and continuous outputs, for the set its events come from:
    // at first the stages' own (read before any frame), then each set swapped in.
    const std::vector<Pattern>* patterns = &r.stage.pattern_set().patterns;
    std::vector<std::optional<TriggerFanOut>> fan_outs(static_cast<std::size_t>(r.performers()));
    std::vector<std::optional<ContinuousCollector>> continuous(fan_outs.size());
    auto follow = [&](int k, const TemplateMembers& members) {
        const double fps = r.fps[static_cast<std::size_t>(k)];
        fan_outs[static_cast<std::size_t>(k)].emplace(members, patterns->size(), fps);
        continuous[static_cast<std::size_t>(k)].emplace(members, patterns->size(), fps);
    };
    for (int k = 0; k < r.performers(); ++k) follow(k, r.stage_of(k).bank().membership());
    auto latency = std::make_unique<LatencyHistogram>();
    std::int64_t now = 0;
    int performer = 0;  // whose event is being handed on
    auto deliver = [&](const Trigger& fired, std::size_t i) {
        // The clock is read once per 64 of a frame's triggers (a gesture may drive thousands
        // of cues; a clock read costs about as much as handing one to a sink).
        if (i % 64 == 0) now = now_ns();
        Trigger t = fired;
        t.performer = name_of(performer);
        t.performer_index = performer;
        const double us = static_cast<double>(now - t.arrival_ns) / 1000.0;
        latency->add(us);
        for (Sink* s : sinks) s->trigger(t, (*patterns)[static_cast<std::size_t>(t.pattern)], us);
        ++counts.triggers;
    };
    auto fan_out_of = [&](int k) -> TriggerFanOut& { return *fan_outs[static_cast<std::size_t>(k)]; };
    auto flush_all = [&] {
        for (performer = 0; performer < r.performers(); ++performer) fan_out_of(performer).flush(deliver);
    };
    MatchEvent e;
    int polls = 0;
    while (!r.failure.failed()) {
        const std::uint32_t seen = r.doorbell.seen();
        while (r.events.pop(e)) {
            polls = 0;
            if (std::holds_alternative<PatternsSwapped>(e)) {
                flush_all();  // every performer's events before it are the set's before, now all delivered
                const PatternSet& after = r.sets.arrive();  // the set before it retired
                patterns = &after.patterns;
                for (int k = 0; k < r.performers(); ++k) follow(k, after.membership(k));
                for (Sink* s : sinks) s->patterns_changed(*patterns);
                continue;
            }
            performer = performer_of(e);
            if (!heard[static_cast<std::size_t>(performer)]) {  // a late performer's first event
                heard[static_cast<std::size_t>(performer)] = true;
                r.names[static_cast<std::size_t>(performer)] = source.fixed_performer_name(performer);
                several = true;
            }
            ContinuousCollector& collector = *continuous[static_cast<std::size_t>(performer)];
            const bool continuous_event = collector.add(e, [&](const Continuous& tick) {
                fan_out_of(performer).flush(deliver);  // the frame's triggers first
                Continuous c = tick;
                c.performer = name_of(performer);
                c.performer_index = performer;
                for (Sink* s : sinks) s->continuous(c, *patterns);
            });
            if (!continuous_event) fan_out_of(performer).add(e, deliver);
        }
        if (r.stage_done.load(std::memory_order_acquire) && r.events.read_available() == 0) {
            flush_all();
            break;
        }
        // Asleep at once, no spinning first: at full speed events come every few tens of
        // microseconds, and a spinning sink thread would take a core from the frames.
        if (poll)
            idle(true, polls);
        else
            r.doorbell.wait(seen);
    }
    counts.p50_us = latency->quantile(0.5);
    counts.p99_us = latency->quantile(0.99);
    counts.max_us = latency->max();
    return counts;
}

}  // namespace

Pipeline::Pipeline(std::vector<Pattern> patterns, std::vector<Sink*> sinks, PipelineOptions options)
    : patterns_(std::move(patterns)), sinks_(std::move(sinks)), options_(options) {}

Summary Pipeline::run(Source& source, std::stop_token stop) {
    PerformerSetups performers = performer_setups(source);
    const bool live = source.live();
    auto r = std::make_unique<PipelineRun>(patterns_, std::move(performers), options_, live);
    {
        const std::lock_guard lock(swap_mutex_);
        running_ = options_.swap_history_s > 0 ? r.get() : nullptr;
    }
    // Whatever way run() ends, swap_patterns stops posting to this run before it is freed.
    struct EndSwaps {
        Pipeline& p;
        ~EndSwaps() {
            const std::lock_guard lock(p.swap_mutex_);
            p.running_ = nullptr;
        }
    } end_swaps{*this};
    std::stop_callback forward_stop(stop, [&r] { r->halt.request_stop(); });
    // A polling per-frame thread needs no ring: the source then pays no barrier per frame.
    QueuePort port(r->frames, options_.poll ? nullptr : &r->frame_bell, r->kinematics, r->halt.get_token());
    // A stop or a failure wakes whichever thread sleeps.
    std::stop_callback wake_on_halt(r->halt.get_token(), [&r] {
        r->frame_bell.ring();
        r->doorbell.ring();
    });
    SinkCounts sunk;
    const std::int64_t t0 = now_ns();
    {
        std::jthread source_thread([&] {
            r->failure.guard(r->halt, [&] { source.run(port, r->halt.get_token()); });
            r->source_done.store(true, std::memory_order_release);
            r->frame_bell.ring();
        });
        std::jthread stage_thread([&] {
            r->failure.guard(r->halt, [&] { run_stage(*r, options_.poll); });
            r->stage_done.store(true, std::memory_order_release);
            r->doorbell.ring();
        });
        r->failure.guard(r->halt, [&] { sunk = run_sinks(*r, source, sinks_, options_.sink_poll); });
    }  // both threads joined
    r->failure.rethrow();

    StageSummary staged = r->stage.finish();
    // Several performers: their frames and segments added up, the slowest one's latencies.
    for (auto& other : r->others) {
        const StageSummary o = other->finish();
        staged.frames += o.frames;
        staged.segments += o.segments;
        staged.latency_p50_us = std::max(staged.latency_p50_us, o.latency_p50_us);
        staged.latency_p99_us = std::max(staged.latency_p99_us, o.latency_p99_us);
        staged.latency_max_us = std::max(staged.latency_max_us, o.latency_max_us);
    }
    Summary sum;
    sum.frames = staged.frames;
    sum.segments = staged.segments;
    sum.triggers = sunk.triggers;
    sum.dropped = port.dropped() + r->outlet->dropped_triggers();
    sum.seconds = static_cast<double>(now_ns() - t0) / 1e9;
    sum.frames_per_s = sum.seconds > 0 ? static_cast<double>(sum.frames) / sum.seconds : 0;
    sum.latency_p50_us = staged.latency_p50_us;
    sum.latency_p99_us = staged.latency_p99_us;
    sum.latency_max_us = staged.latency_max_us;
    sum.trigger_latency_p50_us = sunk.p50_us;
    sum.trigger_latency_p99_us = sunk.p99_us;
    sum.trigger_latency_max_us = sunk.max_us;
    sum.source_counters = source.counters();
    sum.source_fault = source.most_frequent_fault();
    sum.continuous_dropped = r->outlet->dropped_progress();
    sum.swaps = r->sets.taken();
    for (Sink* s : sinks_) s->finish(sum);
    return sum;
}

std::int64_t Pipeline::swaps() const {
    const std::lock_guard lock(swap_mutex_);
    return running_ ? running_->sets.taken() : 0;
}

bool Pipeline::swap_patterns(std::vector<Pattern> patterns) {
    const std::lock_guard lock(swap_mutex_);
    if (!running_) return false;
    // Built here, on the caller's thread; the sets no thread uses any more are freed here too.
    // A matching for each performer's stage, at its rate.
    running_->sets.post(std::make_unique<PatternSet>(std::move(patterns), std::span<const double>(running_->fps),
                                                     running_->stage.gating()));
    running_->frame_bell.ring();  // an idle per-frame thread takes it now
    return true;
}

}  // namespace kinedex::stream
