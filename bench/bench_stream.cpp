// The live pipeline at full speed: frames given as device quaternions (decoded to channels
// by the source, no file parsing), 1, 100 and 10,000 patterns; and, side by side, the
// per-frame cost of continuous DTW over joint positions against every template.
#include <benchmark/benchmark.h>

#include <atomic>

#include "core/pattern.hpp"
#include "firmware_host/device_skeleton.hpp"
#include "sim/humanoid.hpp"
#include "stream/pipeline.hpp"

namespace kinedex {
namespace {

struct LiveCorpus {
    Motion motion;
    proto::Descriptor descriptor;
    std::vector<proto::DeviceFrame> frames;
    std::vector<Pattern> patterns;  // learned from sim examples, one per action
};

const LiveCorpus& live_corpus() {
    static LiveCorpus c = [] {
        LiveCorpus c;
        sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 120, 5));
        c.motion = s.motion;
        c.descriptor = proto::descriptor_for(c.motion.skeleton, c.motion.fps, false, "bench");
        for (int f = 0; f < c.motion.frames; ++f) {
            proto::DeviceFrame d;
            proto::device_frame_for(c.motion.skeleton, c.motion.frame(f), d);
            c.frames.push_back(d);
        }
        // Patterns: examples from three other performers.
        std::vector<std::vector<std::vector<std::uint32_t>>> ex(sim::kActionCount);
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            sim::Session t = sim::make_session(sim::spec_for_duration(sim::all_actions(), 30, seed));
            RigMap rig = map_rig(t.motion.skeleton, "sim");
            auto codes = compute_features(compute_poses(t.motion, rig), rest_body_units(t.motion.skeleton, rig));
            for (const auto& l : t.labels)
                ex[static_cast<int>(l.action)].push_back(decimate(std::span(codes).subspan(l.start, l.end - l.start), 4));
        }
        for (int a = 0; a < sim::kActionCount; ++a)
            if (!ex[a].empty()) c.patterns.push_back(learn_pattern(sim::action_name(static_cast<sim::Action>(a)), ex[a], {}));
        return c;
    }();
    return c;
}

class QuaternionSource final : public stream::Source {
public:
    explicit QuaternionSource(int frames) : frames_(frames) {}
    stream::StreamSetup setup() override {
        const auto& c = live_corpus();
        stream::StreamSetup s;
        s.skeleton = proto::skeleton_for(c.descriptor);
        s.rig = map_rig(s.skeleton, "bench");
        s.fps = c.motion.fps;
        s.units = rest_body_units(s.skeleton, s.rig);
        return s;
    }
    bool live() const override { return false; }
    void run(stream::FramePort& out, const std::atomic<bool>&) override {
        const auto& c = live_corpus();
        stream::SkeletonFrame f;
        f.channel_count = proto::skeleton_for(c.descriptor).channel_count;
        for (int i = 0; i < frames_; ++i) {
            proto::channels_for(c.descriptor, c.frames[i % c.frames.size()], f.channels.data());
            f.index = i;
            out.push(f);
        }
    }

private:
    int frames_;
};

class NullSink final : public stream::Sink {
public:
    void trigger(const stream::Trigger&, const Pattern&, double) override { ++count; }
    std::int64_t count = 0;
};

void BM_PipelineQuaternions(benchmark::State& state) {
    const auto& c = live_corpus();
    std::vector<Pattern> patterns;
    for (int i = 0; i < state.range(0); ++i) patterns.push_back(c.patterns[i % c.patterns.size()]);
    const int frames = state.range(0) >= 10000 ? 2000 : 40000;
    NullSink sink;
    stream::Summary sum;
    for (auto _ : state) {
        stream::Pipeline pipeline(patterns, {&sink});
        QuaternionSource source(frames);
        std::atomic<bool> stop{false};
        sum = pipeline.run(source, stop);
    }
    state.counters["patterns"] = static_cast<double>(patterns.size());
    state.counters["frames_per_s"] = sum.frames_per_s;
    state.counters["us_per_frame"] = 1e6 / sum.frames_per_s;
    state.counters["dropped"] = static_cast<double>(sum.dropped);
}

// The peer: continuous DTW against every template on every frame (as gesture toolkits
// do), templates of normalized joint positions, one DTW column per frame and template.
void BM_ContinuousDtwPeer(benchmark::State& state) {
    const auto& c = live_corpus();
    RigMap rig = map_rig(c.motion.skeleton, "sim");
    Poses poses = compute_poses(c.motion, rig);
    const int templates = static_cast<int>(state.range(0)), length = 45;  // 1.5 s at 30 Hz
    std::vector<std::vector<float>> d1(templates, std::vector<float>(length, 1e30f)), d0 = d1;
    std::vector<std::array<Vec3, kJointCount>> tmpl(length);
    for (int i = 0; i < length; ++i)
        for (std::size_t j = 0; j < kJointCount; ++j) tmpl[i][j] = poses.frame(i * 4)[j] - poses.frame(i * 4)[root];
    int f = 0;
    for (auto _ : state) {
        const Vec3* p = poses.frame(f++ % poses.frames);
        for (int t = 0; t < templates; ++t) {
            for (int i = 0; i < length; ++i) {
                float cost = 0;
                for (std::size_t j = 0; j < kJointCount; ++j) cost += distance(tmpl[i][j], p[j] - p[root]);
                const float best = i == 0 ? 0 : std::min(d1[t][i - 1], std::min(d1[t][i], d0[t][i - 1]));
                d0[t][i] = best + cost;
            }
            std::swap(d0[t], d1[t]);
        }
        benchmark::DoNotOptimize(d1[0].data());
    }
    state.counters["templates"] = templates;  // one iteration is one frame: the time is the per-frame cost
}

BENCHMARK(BM_PipelineQuaternions)->Arg(1)->Arg(100)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_ContinuousDtwPeer)->Arg(1)->Arg(100)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace kinedex
