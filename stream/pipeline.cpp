#include "stream/pipeline.hpp"

#include <algorithm>
#include <boost/lockfree/spsc_queue.hpp>
#include <chrono>
#include <thread>

#include "core/offline/pattern_search.hpp"
#include "core/offline/poses.hpp"
#include "core/offline/rig_map.hpp"
#include "core/runtime/rotation_fk.hpp"
#include "core/runtime/template_features.hpp"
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
using PoseQueue = boost::lockfree::spsc_queue<PoseFrame>;
using TriggerQueue = boost::lockfree::spsc_queue<TemplateFire>;
constexpr std::size_t kPoseBatch = 32;  // frames the per-frame stage takes from the ring at once

// Waiting for a queue, called with the number of empty polls so far. Polling spins
// (a frame is usually a fraction of a microsecond away, a yield is a system call after
// which the scheduler may give the core away for tens of microseconds, and a futex
// wake-up measured 70 us at the median here), yielding only once in a while so that a
// machine with more busy threads than cores still makes progress. Napping instead frees
// the core at the cost of a timer wake-up (a millisecond or so) per frame.
void idle(bool poll, int& polls) {
    if (!poll) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        return;
    }
    if (++polls % 512 == 0) {
        std::this_thread::yield();
        return;
    }
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

// Forward kinematics for the stream's frame encoding, planned before the first frame.
class Kinematics {
public:
    explicit Kinematics(const StreamSetup& s) : rotations_(s.encoding == FrameEncoding::local_rotations) {
        if (rotations_)
            rotation_fk_ = RotationFkPlan(s.skeleton, s.rig, s.z_up);
        else
            fk_ = FkPlan(s.skeleton, s.rig, s.z_up);
    }
    void run(const SkeletonFrame& f, Vec3* joints) {
        if (rotations_)
            rotation_fk_.run(f.channels.data(), joints);
        else
            fk_.run(f.channels.data(), joints);
    }
    // count (at most kFkLanes) frames at once, the same joints as run() on each.
    void run_block(const SkeletonFrame* f, int count, PoseFrame* out) {
        const float* rows[kFkLanes];
        for (int i = 0; i < count; ++i) rows[i] = f[i].channels.data();
        run_rows(rows, count, out);
    }
    void run_rows(const float* const* rows, int count, PoseFrame* out) {
        if (rotations_) {
            for (int i = 0; i < count; ++i) rotation_fk_.run(rows[i], out[i].joints.data());
            return;
        }
        Vec3* joints[kFkLanes];
        for (int i = 0; i < count; ++i) joints[i] = out[i].joints.data();
        fk_.run_frames(rows, count, joints);
    }

private:
    bool rotations_;
    FkPlan fk_;
    RotationFkPlan rotation_fk_;
};

// The source side of the pose queue: stamps arrival, runs the first per-frame stage
// (forward kinematics, on the source's thread: the queue then carries 24 joints rather
// than the channels, and the two cores share the work), and enqueues without allocating
// (the ring is allocated before the first frame). Full queue: a live source drops and
// counts; a replay yields until there is room (back-pressure).
class QueuePort final : public FramePort {
public:
    QueuePort(PoseQueue& q, Kinematics& fk, bool live, const std::atomic<bool>& stop)
        : q_(q), fk_(fk), live_(live), stop_(stop) {}
    bool push(SkeletonFrame& f) override {
        f.arrival_ns = now_ns();
        poses_[0].index = f.index;
        poses_[0].arrival_ns = f.arrival_ns;
        poses_[0].channels = nullptr;  // its joints are computed here (a push_rows block may have left a pointer)
        fk_.run(f, poses_[0].joints.data());
        return enqueue(1) == 1;
    }
    int push_block(SkeletonFrame* f, int count) override {
        const std::int64_t arrival = now_ns();
        for (int i = 0; i < count; ++i) {
            f[i].arrival_ns = arrival;
            poses_[i].index = f[i].index;
            poses_[i].arrival_ns = arrival;
            poses_[i].channels = nullptr;
        }
        fk_.run_block(f, count, poses_.data());
        return enqueue(count);
    }
    int push_rows(const float* const* rows, int, std::int64_t first, int count) override {
        count = std::min(count, kBlock);
        const std::int64_t arrival = now_ns();
        // Every kDeferEvery-th block's kinematics run on the per-frame thread: at full
        // speed the kinematics were the larger share of a frame's work, and that thread
        // waited for this one (a 90 MB replay's pipeline part went from 1.9 to 2.6-3.2 M
        // frames a second; every third or fifth block measured the same or slower).
        const bool defer = ++row_blocks_ % kDeferEvery == 0;
        for (int i = 0; i < count; ++i) {
            poses_[i].index = first + i;
            poses_[i].arrival_ns = arrival;
            poses_[i].channels = defer ? rows[i] : nullptr;
        }
        if (!defer) fk_.run_rows(rows, count, poses_.data());
        return enqueue(count);
    }
    std::int64_t dropped() const { return dropped_.load(); }

private:
    static constexpr int kDeferEvery = 4;
    // Queues poses_[0, count): how many went in (the rest dropped, for a live source).
    int enqueue(int count) {
        int queued = 0, polls = 0;
        while (queued < count) {
            queued += static_cast<int>(q_.push(poses_.data() + queued, static_cast<std::size_t>(count - queued)));
            if (queued == count) break;
            if (live_ || stop_.load(std::memory_order_relaxed)) {
                dropped_.fetch_add(count - queued, std::memory_order_relaxed);
                break;
            }
            idle(true, polls);
        }
        return queued;
    }

    PoseQueue& q_;
    Kinematics& fk_;
    std::array<PoseFrame, FramePort::kBlock> poses_;
    bool live_;
    const std::atomic<bool>& stop_;
    std::atomic<std::int64_t> dropped_{0};
    std::int64_t row_blocks_ = 0;
};

}  // namespace

Pipeline::Pipeline(std::vector<Pattern> patterns, std::vector<Sink*> sinks, PipelineOptions options)
    : patterns_(std::move(patterns)), sinks_(std::move(sinks)), options_(options) {}

Pipeline::~Pipeline() = default;

Summary Pipeline::run(Source& source, const std::atomic<bool>& stop) {
    const StreamSetup setup = source.setup();
    PoseQueue frames(options_.frame_queue);
    TriggerQueue triggers(options_.trigger_queue);
    // Everything the per-frame stages need is built here, before the first frame.
    Kinematics fk(setup);
    QueuePort port(frames, fk, source.live(), stop);
    std::atomic<bool> source_done{false}, worker_done{false};
    std::atomic<std::int64_t> trigger_drops{0};
    const bool live = source.live();

    Kinematics deferred_fk(setup);  // for frames whose kinematics the source left to this stage
    FeatureTracker tracker(setup.units, setup.fps);
    OnlineSegmenter segmenter;
    OnlineMatcher matcher(patterns_, setup.fps);
    // The 39-feature set costs about as much as the 31, so it runs only for patterns in it.
    TemplateFeatureTracker template_tracker(setup.units, setup.fps);
    const bool track_templates = matcher.uses_templates();
    const bool track_segments = matcher.uses_segments();
    auto histogram = std::make_unique<LatencyHistogram>();
    auto batch = std::make_unique<std::array<PoseFrame, kPoseBatch>>();
    std::int64_t processed = 0, segments = 0;

    const std::int64_t t0 = now_ns();
    std::thread source_thread([&] {
        source.run(port, stop);
        source_done.store(true, std::memory_order_release);
    });
    // Triggers posted by the per-frame stage. Unless it polls, the sink thread sleeps on
    // this count (a futex: the per-frame stage only wakes it, which never blocks), so on a
    // two-core machine the source and the per-frame stage each keep a core.
    std::atomic<std::uint32_t> posted{0};
    auto post = [&posted] {
        posted.fetch_add(1, std::memory_order_release);
        posted.notify_one();
    };
    // The per-frame stage: no allocation, no lock, no logging from here on.
    std::thread worker([&] {
        auto process = [&](const PoseFrame& f, const FrameCodes& codes) {
            bool any = false;
            // Full trigger queue. Live: drop and count (the stage never waits). A replay
            // loses no trigger: wake the sinks and wait for room, as its source waits.
            auto send = [&](const TemplateFire& e) {
                if (triggers.push(e)) return true;
                if (live) {
                    trigger_drops.fetch_add(static_cast<std::int64_t>(e.triggers(matcher.bank())),
                                            std::memory_order_relaxed);
                    return false;
                }
                post();
                int full_polls = 0;
                while (!triggers.push(e)) idle(true, full_polls);
                return true;
            };
            segmenter.push(codes, f.index, [&](const SegmentEvent& s) {
                ++segments;
                if (!track_segments) return;
                matcher.on_segment(s.set, s.code, s.start, [&](TemplateFire e) {
                    e.arrival_ns = f.arrival_ns;
                    send(e);
                    any = true;
                });
            });
            const PatternFrame pattern_codes{combined_code(codes),
                                             track_templates ? template_tracker.step(f.joints.data()) : 0};
            matcher.push_templates(pattern_codes, f.index, [&](TemplateFire e) {
                e.arrival_ns = f.arrival_ns;
                send(e);
                any = true;
            });
            if (any) send(TemplateFire{-1, f.index, f.arrival_ns, 0});  // the frame's last event
            if (any) post();  // one wake-up per frame, however many patterns fired
            ++processed;
            histogram->add(static_cast<double>(now_ns() - f.arrival_ns) / 1000.0);
        };
        int polls = 0;
        while (true) {
            // Frames are taken a batch at a time (whatever is there, up to a batch) into
            // this thread's own buffer, so the ring's read index, which the source reads on
            // every push, changes once a batch, and the source refills the freed slots
            // while this thread works on copies; popping one frame at a time kept the two
            // cores trading the index's cache line every frame (about 0.3 us of 0.7 a frame
            // at full speed).
            // The features of frames that are there together go four at a time (one per
            // vector lane, the same codes as one at a time).
            if (const std::size_t n = frames.pop(batch->data(), batch->size())) {
                for (std::size_t i = 0; i < n;) {  // deferred kinematics, a block at a time
                    if (!(*batch)[i].channels) {
                        ++i;
                        continue;
                    }
                    const float* rows[kFkLanes];
                    int count = 0;
                    while (count < kFkLanes && i + count < n && (*batch)[i + count].channels)
                        rows[count] = (*batch)[i + count].channels, ++count;
                    deferred_fk.run_rows(rows, count, batch->data() + i);
                    i += static_cast<std::size_t>(count);
                }
                for (std::size_t i = 0; i < n; i += FeatureTracker::kBlock) {
                    const int count = static_cast<int>(std::min<std::size_t>(FeatureTracker::kBlock, n - i));
                    const Vec3* joints[FeatureTracker::kBlock];
                    FrameCodes codes[FeatureTracker::kBlock];
                    for (int l = 0; l < count; ++l) joints[l] = (*batch)[i + l].joints.data();
                    if (count == 1)
                        codes[0] = tracker.step(joints[0]);
                    else
                        tracker.step_block(joints, count, codes);
                    for (int l = 0; l < count; ++l) process((*batch)[i + l], codes[l]);
                }
                polls = 0;
                continue;
            }
            if (source_done.load(std::memory_order_acquire) && frames.read_available() == 0) break;
            idle(options_.poll, polls);
        }
        worker_done.store(true, std::memory_order_release);
        post();
    });
    // The sinks, on this thread: template events expanded to one trigger per pattern.
    std::int64_t fired = 0;
    TriggerFanOut fan_out(matcher.bank(), patterns_.size(), setup.fps);
    auto trigger_latency = std::make_unique<LatencyHistogram>();
    std::int64_t now = 0;
    auto deliver = [&](const Trigger& t, std::size_t i) {
        // The clock is read once per 64 of a frame's triggers (a gesture may drive thousands
        // of cues; a clock read costs about as much as handing one to a sink here).
        if (i % 64 == 0) now = now_ns();
        const double latency = static_cast<double>(now - t.arrival_ns) / 1000.0;
        trigger_latency->add(latency);
        for (Sink* s : sinks_) s->trigger(t, patterns_[t.pattern], latency);
        ++fired;
    };
    TemplateFire e;
    int polls = 0;
    while (true) {
        const std::uint32_t seen = posted.load(std::memory_order_acquire);
        while (triggers.pop(e)) {
            fan_out.add(e, deliver);
            polls = 0;
        }
        if (worker_done.load(std::memory_order_acquire) && triggers.read_available() == 0) {
            fan_out.flush(deliver);
            break;
        }
        if (options_.sink_poll)
            idle(true, polls);
        else
            posted.wait(seen, std::memory_order_acquire);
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
    sum.trigger_latency_p50_us = trigger_latency->quantile(0.5);
    sum.trigger_latency_p99_us = trigger_latency->quantile(0.99);
    sum.trigger_latency_max_us = trigger_latency->max();
    sum.source_counters = source.counters();
    for (Sink* s : sinks_) s->finish(sum);
    return sum;
}

int FramePort::push_rows(const float* const* rows, int channel_count, std::int64_t first, int count) {
    std::array<SkeletonFrame, kBlock> frames;
    count = std::min(count, kBlock);
    channel_count = std::min(channel_count, kMaxChannels);
    for (int i = 0; i < count; ++i) {
        frames[i].index = first + i;
        frames[i].channel_count = channel_count;
        std::copy(rows[i], rows[i] + channel_count, frames[i].channels.begin());
    }
    return push_block(frames.data(), count);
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
