#include "stream/pipeline.hpp"

#include <boost/lockfree/spsc_queue.hpp>

#include <chrono>
#include <thread>

#include "stream/latency_histogram.hpp"
#include "stream/online_matcher.hpp"
#include "stream/online_segmenter.hpp"

namespace kinedex::stream {

std::int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

namespace {

// Boost.Lockfree's single-producer single-consumer ring: fixed capacity allocated once,
// push and pop never allocate, and its atomics (unlike standalone fences) are visible to
// ThreadSanitizer, so the TSan build can check the pipeline.
using FrameQueue = boost::lockfree::spsc_queue<SkeletonFrame>;
using TriggerQueue = boost::lockfree::spsc_queue<Trigger>;

// Waiting for a queue: polling (yield) keeps the latency to a few microseconds; napping
// frees the core at the cost of a timer wake-up (a millisecond or so) per frame.
void idle(bool poll) {
    if (poll) std::this_thread::yield();
    else std::this_thread::sleep_for(std::chrono::microseconds(200));
}

// The source side of the frame queue: stamps arrival, then enqueues without allocating
// (the ring is allocated before the first frame). Full queue: a live source drops and counts; a
// replay yields until there is room (back-pressure).
class QueuePort final : public FramePort {
public:
    QueuePort(FrameQueue& q, bool live, const std::atomic<bool>& stop) : q_(q), live_(live), stop_(stop) {}
    bool push(SkeletonFrame& f) override {
        f.arrival_ns = now_ns();
        while (!q_.push(f)) {
            if (live_ || stop_.load(std::memory_order_relaxed)) {
                dropped_.fetch_add(1, std::memory_order_relaxed);
                return false;
            }
            std::this_thread::yield();
        }
        return true;
    }
    std::int64_t dropped() const { return dropped_.load(); }

private:
    FrameQueue& q_;
    bool live_;
    const std::atomic<bool>& stop_;
    std::atomic<std::int64_t> dropped_{0};
};

}  // namespace

Pipeline::Pipeline(std::vector<Pattern> patterns, std::vector<Sink*> sinks, PipelineOptions options)
    : patterns_(std::move(patterns)), sinks_(std::move(sinks)), options_(options) {}

Pipeline::~Pipeline() = default;

Summary Pipeline::run(Source& source, const std::atomic<bool>& stop) {
    const StreamSetup setup = source.setup();
    FrameQueue frames(options_.frame_queue);
    TriggerQueue triggers(options_.trigger_queue);
    QueuePort port(frames, source.live(), stop);
    std::atomic<bool> source_done{false}, worker_done{false};
    std::atomic<std::int64_t> trigger_drops{0};

    // Everything the per-frame stage needs is built here, before the first frame.
    FkPlan fk(setup.skeleton, setup.rig, setup.z_up);
    FeatureTracker tracker(setup.units, setup.fps);
    OnlineSegmenter segmenter;
    OnlineMatcher matcher(patterns_, setup.fps);
    auto histogram = std::make_unique<LatencyHistogram>();
    std::int64_t processed = 0, segments = 0;
    std::array<Vec3, kJointCount> joints;

    const std::int64_t t0 = now_ns();
    std::thread source_thread([&] {
        source.run(port, stop);
        source_done.store(true, std::memory_order_release);
    });
    // The per-frame stage: no allocation, no lock, no logging from here on.
    std::thread worker([&] {
        SkeletonFrame f;
        while (true) {
            if (!frames.pop(f)) {
                if (source_done.load(std::memory_order_acquire) && frames.read_available() == 0) break;
                idle(options_.poll);
                continue;
            }
            fk.run(f.channels.data(), joints.data());
            const FrameCodes codes = tracker.step(joints.data());
            segmenter.push(codes, f.index, [&](const SegmentEvent&) { ++segments; });
            matcher.push(codes, f.index, [&](Trigger t) {
                t.t = static_cast<double>(f.index) / setup.fps;
                t.arrival_ns = f.arrival_ns;
                if (!triggers.push(t)) trigger_drops.fetch_add(1, std::memory_order_relaxed);
            });
            ++processed;
            histogram->add(static_cast<double>(now_ns() - f.arrival_ns) / 1000.0);
        }
        worker_done.store(true, std::memory_order_release);
    });
    // The sinks, on this thread.
    std::int64_t fired = 0;
    Trigger t;
    while (true) {
        if (triggers.pop(t)) {
            const double latency = static_cast<double>(now_ns() - t.arrival_ns) / 1000.0;
            for (Sink* s : sinks_) s->trigger(t, patterns_[t.pattern], latency);
            ++fired;
        } else if (worker_done.load(std::memory_order_acquire) && triggers.read_available() == 0) {
            break;
        } else {
            idle(options_.poll);
        }
    }
    source_thread.join();
    worker.join();

    Summary sum;
    sum.frames = processed;
    sum.triggers = fired;
    sum.dropped = port.dropped() + trigger_drops.load();
    sum.segments = segments;
    sum.seconds = static_cast<double>(now_ns() - t0) / 1e9;
    sum.frames_per_s = sum.seconds > 0 ? static_cast<double>(processed) / sum.seconds : 0;
    sum.latency_p50_us = histogram->quantile(0.5);
    sum.latency_p99_us = histogram->quantile(0.99);
    sum.latency_max_us = histogram->max();
    sum.source_counters = source.counters();
    for (Sink* s : sinks_) s->finish(sum);
    return sum;
}

StreamSetup setup_for(const Motion& m, UpAxis up) {
    StreamSetup s;
    s.skeleton = m.skeleton;
    s.rig = map_rig(m.skeleton, m.path);
    s.z_up = is_z_up(m, s.rig, up);
    s.fps = m.fps;
    s.units = rest_body_units(m.skeleton, s.rig);
    s.name = m.path;
    return s;
}

}  // namespace kinedex::stream
