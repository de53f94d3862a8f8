// Several performers in one stream: decoding one frame of two bodies (each body's decoder
// reads every datagram and keeps its own: docs/devices.md, "Several performers"), and two
// sim performers sent at 120 Hz over loopback as MVN characters, Rokoko actors or Motive
// skeletons into the source and the pipeline (packet arrival to trigger).
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "kinedex/core/offline/motion_setup.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/drivers/natnet_decoder.hpp"
#include "kinedex/drivers/natnet_source.hpp"
#include "kinedex/drivers/rokoko_decoder.hpp"
#include "kinedex/drivers/rokoko_source.hpp"
#include "kinedex/drivers/xsens_decoder.hpp"
#include "kinedex/drivers/xsens_source.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/natnet_performer.hpp"
#include "kinedex/sim/rokoko_performer.hpp"
#include "kinedex/sim/vmc_performer.hpp"
#include "kinedex/sim/xsens_performer.hpp"
#include "kinedex/stream/pipeline.hpp"

namespace kinedex {
namespace {

constexpr double kSeconds = 20;

const sim::Session& session(int k) {
    static const sim::Session a = sim::make_session(sim::spec_for_duration(sim::all_actions(), kSeconds, 7));
    static const sim::Session b = sim::make_session(sim::spec_for_duration(sim::all_actions(), kSeconds, 8));
    return k == 0 ? a : b;
}
sim::VmcPerformer vmc(int k) {
    const Motion& m = session(k).motion;
    return sim::VmcPerformer(m, map_rig(m.skeleton, m.path), false);
}

struct CountMvn final : drivers::XsensDecoder::Listener {
    std::int64_t poses = 0;
    void pose(const drivers::MvnPose&) override { ++poses; }
};
struct CountRokoko final : drivers::RokokoDecoder::Listener {
    std::int64_t poses = 0;
    void pose(const drivers::RokokoPose&) override { ++poses; }
};
struct CountNatNet final : drivers::NatNetFrameDecoder::Listener {
    std::int64_t frames = 0;
    void frame(const drivers::NatNetFrame&) override { ++frames; }
};

// One iteration: one frame of two MVN characters (a datagram each), both datagrams read by
// both characters' decoders.
void BM_TwoBodiesDecodeXsens(benchmark::State& state) {
    const sim::XsensPerformer a(vmc(0)), b(vmc(1));
    std::vector<std::vector<std::uint8_t>> datagrams;
    for (int i = 0; i < 256; ++i)
        for (int k = 0; k < 2; ++k)
            for (auto& d : sim::mvn_pose_datagrams((k == 0 ? a : b).frame(i), 0, 0, k, sim::kMvnSegments))
                datagrams.push_back(std::move(d));
    CountMvn count;
    drivers::XsensDecoder first(count, 0), second(count, 1);
    std::uint32_t sample = 0;
    for (auto _ : state) {
        for (int k = 0; k < 2; ++k) {
            auto& d = datagrams[(sample % 256) * 2 + static_cast<std::uint32_t>(k)];
            d[6] = static_cast<std::uint8_t>(sample >> 24), d[7] = static_cast<std::uint8_t>(sample >> 16);
            d[8] = static_cast<std::uint8_t>(sample >> 8), d[9] = static_cast<std::uint8_t>(sample);
            first.feed(d);
            second.feed(d);
        }
        ++sample;
        benchmark::DoNotOptimize(count.poses);
    }
    if (count.poses != 2 * static_cast<std::int64_t>(state.iterations())) state.SkipWithError("a pose was lost");
}

std::vector<std::vector<std::uint8_t>> two_actor_datagrams() {
    const sim::RokokoPerformer a(vmc(0)), b(vmc(1));
    std::vector<std::vector<std::uint8_t>> datagrams;
    for (int i = 0; i < 256; ++i)
        datagrams.push_back(sim::rokoko_datagram(
            {{"Performer", &a.frame(i), a.hip_height()}, {"Performer2", &b.frame(i), b.hip_height()}}, i / 120.0, 120));
    return datagrams;
}

// One iteration: one datagram of two Studio actors, parsed once for both (the second actor
// also followed by the first's decoder, as the source does).
void BM_TwoBodiesDecodeRokoko(benchmark::State& state) {
    const auto datagrams = two_actor_datagrams();
    CountRokoko count;
    drivers::RokokoDecoder first(count, "Performer");
    first.also_follow(count, "Performer2");
    std::size_t i = 0;
    for (auto _ : state) {
        first.feed(datagrams[i++ % datagrams.size()]);
        benchmark::DoNotOptimize(count.poses);
    }
    if (count.poses != 2 * static_cast<std::int64_t>(state.iterations())) state.SkipWithError("a pose was lost");
    state.counters["bytes"] = static_cast<double>(datagrams[0].size());
}

// One iteration: one NatNet 4.1 frame of two skeletons, read by both skeletons' decoders.
void BM_TwoBodiesDecodeNatNet(benchmark::State& state) {
    const sim::NatNetPerformer a(vmc(0), true), b(vmc(1), true);
    const sim::NatNetPerformer* both[] = {&a, &b};
    const sim::NatNetStreamLayout layout;
    std::vector<std::vector<std::uint8_t>> frames;
    for (int i = 0; i < 256; ++i) {
        const sim::MotiveFramePose* poses[] = {&a.frame(i), &b.frame(i)};
        frames.push_back(sim::natnet_frame_packet(poses, i, i / 120.0, layout));
    }
    drivers::NatNetModel model;
    if (drivers::parse_natnet_model(sim::natnet_model_packet(both, layout), {layout.major, layout.minor}, model)
            .failed() ||
        model.skeletons.size() != 2) {
        state.SkipWithError("the model did not parse");
        return;
    }
    CountNatNet count;
    drivers::NatNetFrameDecoder first(count, {layout.major, layout.minor}, model.skeletons[0]),
        second(count, {layout.major, layout.minor}, model.skeletons[1]);
    std::uint32_t number = 0;
    for (auto _ : state) {
        auto& f = frames[number % frames.size()];
        for (int k = 0; k < 4; ++k) f[4 + k] = static_cast<std::uint8_t>(number >> (8 * k));
        first.feed(f);
        second.feed(f);
        ++number;
        benchmark::DoNotOptimize(count.frames);
    }
    if (count.frames != 2 * static_cast<std::int64_t>(state.iterations())) state.SkipWithError("a frame was lost");
    state.counters["bytes"] = static_cast<double>(frames[0].size());
}

class NullSink final : public stream::Sink {
public:
    void trigger(const stream::Trigger&, const Pattern&, double) override {}
};

// Every labelled action of the first performer's session a pattern (triggers come often,
// for both: the second performs the same actions).
std::vector<Pattern> patterns() {
    const sim::Session& s = session(0);
    const RigMap rig = map_rig(s.motion.skeleton, s.motion.path);
    const auto codes = compute_features(compute_poses(s.motion, rig), rest_body_units(s.motion.skeleton, rig));
    std::vector<PatternCode> all;
    for (const auto& c : codes) all.push_back(combined_code(c));
    std::vector<Pattern> out;
    for (std::size_t l = 0; l < s.labels.size(); ++l) {
        const auto& label = s.labels[l];
        std::vector<std::vector<PatternCode>> ex = {
            decimate(std::span(all).subspan(static_cast<std::size_t>(label.start),
                                            static_cast<std::size_t>(label.end - label.start)),
                     4)};
        out.push_back(learn_pattern(std::string(sim::action_name(label.action)) + std::to_string(l), ex, {}, {}));
    }
    return out;
}

const std::vector<Pattern>& learned_patterns() {
    static const std::vector<Pattern> learned = patterns();
    return learned;
}

void report(benchmark::State& state, const stream::Summary& sum, int performers) {
    state.counters["performers"] = performers;
    state.counters["frames"] = static_cast<double>(sum.frames);
    state.counters["triggers"] = static_cast<double>(sum.triggers);
    state.counters["dropped"] = static_cast<double>(sum.dropped);
    state.counters["frame_p99_us"] = sum.latency_p99_us;
    state.counters["trigger_p50_us"] = sum.trigger_latency_p50_us;
    state.counters["trigger_p99_us"] = sum.trigger_latency_p99_us;
    state.counters["trigger_max_us"] = sum.trigger_latency_max_us;
}

// Runs the source with the patterns (learned before the source opened: the frames that
// came while it waited are in the latencies from their arrival) until `sending` has ended
// (and 200 ms more).
stream::Summary run_until_sent(stream::Source& source, std::jthread& sending) {
    NullSink sink;
    stream::Pipeline pipeline(learned_patterns(), {&sink});
    std::stop_source stop;
    std::jthread stopper([&] {
        sending.join();
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        stop.request_stop();
    });
    return pipeline.run(source, stop.get_token());
}

// Two performers (20 s sessions) at 120 Hz in real time over loopback; the futex waits
// (the default). One iteration is the whole session.
void BM_TwoPerformersLoopbackXsens(benchmark::State& state) {
    learned_patterns();  // before the source opens
    const sim::XsensPerformer a(vmc(0)), b(vmc(1));
    const sim::XsensPerformer* both[] = {&a, &b};
    stream::Summary sum;
    int performers = 0;
    for (auto _ : state) {
        drivers::XsensOptions o;
        o.port = 0;
        o.fps = 120;  // as the VMC bench: the rate given, the stream starts at the first poses
        o.performers = 2;
        drivers::XsensSource source(o);
        std::jthread sending([&](std::stop_token stop) {
            sim::send_xsens(both, "127.0.0.1", source.port(), sim::XsensSendOptions{}, stop);
        });
        source.wait_for_sender({});
        performers = source.performers();
        sum = run_until_sent(source, sending);
    }
    report(state, sum, performers);
}

void BM_TwoPerformersLoopbackRokoko(benchmark::State& state) {
    learned_patterns();  // before the source opens
    const sim::RokokoPerformer a(vmc(0)), b(vmc(1));
    const sim::RokokoPerformer* both[] = {&a, &b};
    stream::Summary sum;
    int performers = 0;
    for (auto _ : state) {
        drivers::RokokoOptions o;
        o.port = 0;
        o.fps = 120;
        o.performers = 2;
        drivers::RokokoSource source(o);
        std::jthread sending([&](std::stop_token stop) {
            sim::send_rokoko(both, "127.0.0.1", source.port(), sim::RokokoSendOptions{}, stop);
        });
        source.wait_for_sender({});
        performers = source.performers();
        sum = run_until_sent(source, sending);
    }
    report(state, sum, performers);
}

void BM_TwoPerformersLoopbackNatNet(benchmark::State& state) {
    learned_patterns();  // before the source opens
    const sim::NatNetPerformer a(vmc(0), true), b(vmc(1), true);
    const sim::NatNetPerformer* both[] = {&a, &b};
    stream::Summary sum;
    int performers = 0;
    for (auto _ : state) {
        std::atomic<int> port{0};
        std::jthread sending([&](std::stop_token stop) {
            sim::serve_natnet(both, "127.0.0.1", 0, sim::NatNetSendOptions{}, stop, [&](int p) { port = p; });
        });
        while (port.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        drivers::NatNetOptions o;
        o.command_port = port.load();
        o.fps = 120;
        drivers::NatNetSource source(o, {});
        performers = source.performers();
        sum = run_until_sent(source, sending);
    }
    report(state, sum, performers);
}

// One body through the pipeline as fast as it goes (a replay's push_wait), with room for
// range(0) performers in all (Source::performer_slots: 8, as an MVN, Studio or Motive
// stream keeps for bodies heard late) or none (1): whether the room costs the one body
// anything per frame. One iteration: the 20 s session's frames, 40 times.
class OneBodyWithRoom final : public stream::Source {
public:
    OneBodyWithRoom(const Motion& m, int slots) : motion_(m), slots_(slots) {}
    stream::StreamSetup setup() override { return setup_for(motion_); }
    stream::StreamSetup performer_setup(int) override { return setup_for(motion_); }
    int performer_slots() const override { return slots_; }
    bool live() const override { return false; }
    void run(stream::FramePort& out, std::stop_token stop) override {
        stream::SkeletonFrame f;
        f.channel_count = motion_.skeleton.channel_count;
        for (int i = 0; i < 40 * motion_.frames && !stop.stop_requested(); ++i) {
            const float* row = motion_.frame(i % motion_.frames);
            std::copy(row, row + f.channel_count, f.channels.begin());
            f.index = i;
            out.push_wait(f);
        }
    }

private:
    const Motion& motion_;
    int slots_;
};

void BM_OneBodyWithRoomForMore(benchmark::State& state) {
    const Motion& m = session(0).motion;
    learned_patterns();
    NullSink sink;
    stream::Summary sum;
    for (auto _ : state) {
        stream::PipelineOptions options;
        options.sink_poll = false;
        options.poll = true;  // as `replay --speed max`
        stream::Pipeline pipeline(learned_patterns(), {&sink}, options);
        OneBodyWithRoom source(m, static_cast<int>(state.range(0)));
        sum = pipeline.run(source);
    }
    state.counters["frames_per_s"] = sum.frames_per_s;
    state.counters["us_per_frame"] = 1e6 / sum.frames_per_s;
    state.counters["triggers"] = static_cast<double>(sum.triggers);
}

BENCHMARK(BM_TwoBodiesDecodeXsens);
BENCHMARK(BM_TwoBodiesDecodeRokoko);
BENCHMARK(BM_TwoBodiesDecodeNatNet);
BENCHMARK(BM_TwoPerformersLoopbackXsens)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TwoPerformersLoopbackRokoko)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TwoPerformersLoopbackNatNet)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OneBodyWithRoomForMore)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace
}  // namespace kinedex
