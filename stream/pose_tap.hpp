// The pipeline's poses for a viewer (a web page's skeleton and feature strip, an example
// recorded from the stream): the per-frame thread offers a frame's joints and features to a
// bounded single-producer single-consumer ring, and a side thread takes them at its own
// pace. The per-frame thread never waits: a full ring drops the pose (counted). Several
// performers (Source::performers): every performer's stage offers its poses, each sample
// says whose, and each performer is offered at the rate one alone would be.
#pragma once
#include <algorithm>
#include <array>
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <span>

#include "kinedex/core/runtime/feature_names.hpp"
#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/vec3.hpp"
#include "kinedex/stream/frame.hpp"

namespace kinedex::stream {

struct PoseSample {
    std::int64_t frame = 0;
    std::int64_t arrival_ns = 0;  // steady clock, when the frame entered the pipeline
    std::array<Vec3, kJointCount> joints{};
    FrameCodes codes{};          // the 31 features, by set
    std::int32_t performer = 0;  // whose stage offered it (Source::performers)
};

class PoseTap {
public:
    // capacity: poses the ring holds; offered_hz: about how many frames a second are offered
    // while not every frame is wanted (every_frame): every k-th frame of the stream (k from
    // its rate), and no two closer than half a period of the arrival clock, so that a
    // replay faster than real time offers no more than a viewer can show rather than a
    // pose copied and handed over for every k-th of its frames.
    explicit PoseTap(std::size_t capacity = 4096, double offered_hz = 60)
        : ring_(capacity), hz_(offered_hz), spacing_ns_(static_cast<std::int64_t>(5e8 / offered_hz)) {}
    // Any thread: every frame is offered (recording an example), or about offered_hz.
    void every_frame(bool on) { every_frame_.store(on, std::memory_order_relaxed); }

    // The per-frame thread (FrameStage): performer `performer`'s rate, at setup (each body
    // may have a clock of its own).
    void setup(double fps, std::int32_t performer = 0) {
        assert(performer >= 0 && performer < kMaxPerformers);
        every_[static_cast<std::size_t>(performer)] = std::max<std::int64_t>(1, std::llround(fps / hz_));
    }
    // Whether performer `performer`'s frame `frame`, which arrived at arrival_ns, is to be
    // offered (then offer it).
    bool wants(std::int64_t frame, std::int64_t arrival_ns, std::int32_t performer = 0) {
        assert(performer >= 0 && performer < kMaxPerformers);
        if (every_frame_.load(std::memory_order_relaxed)) return true;
        std::int64_t& next_ns = next_ns_[static_cast<std::size_t>(performer)];
        if (frame % every_[static_cast<std::size_t>(performer)] != 0 || arrival_ns < next_ns) return false;
        next_ns = arrival_ns + spacing_ns_;
        return true;
    }
    void offer(std::int64_t frame, std::int64_t arrival_ns, const std::array<Vec3, kJointCount>& joints,
               const FrameCodes& codes, std::int32_t performer = 0) {
        if (!ring_.push(PoseSample{frame, arrival_ns, joints, codes, performer}))
            dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    }

    // The side thread: the poses offered since the last take, oldest first, up to out's size.
    std::size_t take(std::span<PoseSample> out) { return ring_.pop(out.data(), out.size()); }
    std::int64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

private:
    boost::lockfree::spsc_queue<PoseSample> ring_;
    double hz_;
    std::int64_t spacing_ns_;
    // The per-frame thread's, per performer: every k-th frame (1 until set up).
    std::array<std::int64_t, kMaxPerformers> every_ = [] {
        std::array<std::int64_t, kMaxPerformers> k;
        k.fill(1);
        return k;
    }();
    std::array<std::int64_t, kMaxPerformers> next_ns_{};  // likewise, per performer
    std::atomic<bool> every_frame_{false};
    std::atomic<std::int64_t> dropped_{0};  // written by the per-frame thread only
};

}  // namespace kinedex::stream
