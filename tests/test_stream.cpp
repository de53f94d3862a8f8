// The live pipeline: replay equals search, no allocation per frame, OSC on loopback.
#include <lo/lo.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>
#include <tuple>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/motion_setup.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/offline/segment_pattern_search.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/drivers/file_replay.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/stream/osc_sink.hpp"
#include "kinedex/stream/pipeline.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/stream_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

TEST(Stream, ReplayEqualsSearchWithSegmentPatterns) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 300, 42));
    const std::vector<Pattern> ps = all_sim_patterns();
    auto offline = offline_fires(ps, s.motion);
    const auto first_segment_pattern = static_cast<int>(sim_patterns().size());
    EXPECT_GT(
        std::count_if(offline.begin(), offline.end(), [&](const Fire& f) { return f.first >= first_segment_pattern; }),
        20)
        << "the segment patterns fire in five minutes of another performer's actions";
    EXPECT_EQ(replay_fires(ps, s.motion), offline);
}

TEST(Stream, ReplayEqualsSearchOnALongSimSession) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 300, 42));
    auto offline = offline_fires(sim_patterns(), s.motion);
    ASSERT_GT(offline.size(), 20u) << "the patterns must fire in five minutes of actions";
    EXPECT_GT(std::count_if(offline.begin(), offline.end(), [](const Fire& f) { return f.first >= 5; }), 10)
        << "the 39-feature patterns fire too";
    EXPECT_EQ(replay_fires(sim_patterns(), s.motion), offline);
}

// The same with every template gated by its keyframes: the live bank (woken by first
// keyframes, catching up from its history of columns) fires exactly what search does.
TEST(Stream, ReplayEqualsSearchWithKeyframes) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 300, 43));
    const std::vector<Fire> offline = offline_fires(sim_patterns(), s.motion, TemplateGating::keyframes);
    ASSERT_GT(offline.size(), 20u);
    EXPECT_EQ(replay_fires(sim_patterns(), s.motion, TemplateGating::keyframes), offline);
}

// Many patterns sharing templates (one gesture driving many cues) travel a template at a
// time and are expanded on the sink thread: every pattern's trigger arrives, in pattern
// order within a frame (not re-sorted here), through a trigger queue far smaller than a
// frame's triggers, with none dropped in a replay.
TEST(Stream, SharedTemplatesFanOutToEveryPatternInOrder) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 60, 42));
    std::vector<Pattern> copies;
    for (int c = 0; c < 40; ++c)
        for (const Pattern& p : sim_patterns()) copies.push_back(p);
    CaptureSink sink;
    stream::PipelineOptions options;
    options.trigger_queue = 8;
    stream::Pipeline pipeline(copies, {&sink}, options);
    drivers::FileReplaySource source(s.motion, 0);
    const stream::Summary sum = pipeline.run(source);
    EXPECT_EQ(sum.dropped, 0);
    std::vector<Fire> in_order = sink.fired;
    sort_fires(in_order);
    EXPECT_EQ(sink.fired, in_order) << "a frame's triggers in pattern order";
    const std::vector<Fire> offline = offline_fires(copies, s.motion);
    ASSERT_GT(offline.size(), 400u);
    EXPECT_EQ(sink.fired, offline);
}

TEST(Stream, ReplayEqualsSearchOnRealClips) {
    KINEDEX_REQUIRE_DATA();
    // Patterns learned on actor bd's squats and kicks, replayed over bk's and dg's clips.
    auto files = expand_motion_paths({data_dir() + "/hdm05/train/10", data_dir() + "/hdm05/train/6"});
    std::vector<std::vector<PatternCode>> squat[2], kick[2];  // per pattern feature set
    std::vector<Motion> others;
    for (const auto& f : files) {
        Motion m = read_motion(f);
        if (f.find("HDM_bd_") != std::string::npos) {
            for (int set = 0; set < 2; ++set)
                (f.find("squat") != std::string::npos ? squat : kick)[set].push_back(
                    decimate(offline_codes(m, static_cast<PatternFeatures>(set)), 4));
        } else {
            others.push_back(std::move(m));
        }
    }
    const LearnOptions in39 = in_set(PatternFeatures::templates39);
    std::vector<Pattern> ps = {learn_pattern("squat", squat[0], kick[0]), learn_pattern("kick", kick[0], squat[0]),
                               learn_pattern("squat39", squat[1], kick[1], in39),
                               learn_pattern("kick39", kick[1], squat[1], in39)};
    // And segment patterns from bd's first squat: the knees alone, and the whole lower set.
    {
        Motion m = read_motion(data_dir() + "/hdm05/train/10/HDM_bd_squat1Reps_001_120.amc");
        RigMap rig = map_rig(m.skeleton, m.path);
        const auto codes = compute_features(compute_poses(m, rig), rest_body_units(m.skeleton, rig));
        const FeatureCode knees = 1u << find_feature("rknee_bent")->bit | 1u << find_feature("lknee_bent")->bit;
        for (FeatureCode mask : {knees, full_mask(FeatureSet::lower)}) {
            Pattern p;

            p.name = "squat_segments" + std::to_string(mask);
            p.body = segment_pattern_from_example(codes, m.fps, FeatureSet::lower, mask, QueryMode::adaptive, 2.0);
            ps.push_back(p);
        }
    }
    std::size_t total = 0, segment_fires = 0;
    for (const Motion& m : others) {
        auto offline = offline_fires(ps, m);
        total += offline.size();
        segment_fires += static_cast<std::size_t>(
            std::count_if(offline.begin(), offline.end(), [](const Fire& f) { return f.first >= 4; }));
        EXPECT_EQ(replay_fires(ps, m), offline) << m.path;
    }
    EXPECT_GT(total, 5u);
    // One example's exact order of knee bends is a narrow pattern: 4 of the others' clips.
    EXPECT_GE(segment_fires, 3u) << "the segment patterns fire in other actors' clips";
}

// Pushes frames in two bursts and reads the allocation counter between them, after the
// pipeline has drained each burst.
class BurstSource final : public stream::Source {
public:
    explicit BurstSource(Motion m) : motion_(std::move(m)), setup_(setup_for(motion_)) {}
    stream::StreamSetup setup() override { return setup_; }
    bool live() const override { return false; }
    void run(stream::FramePort& out, std::stop_token) override {
        stream::SkeletonFrame f;
        f.channel_count = motion_.skeleton.channel_count;
        auto push_range = [&](int a, int b) {
            for (int i = a; i < b; ++i) {
                const float* row = motion_.frame(i % motion_.frames);
                std::copy(row, row + f.channel_count, f.channels.begin());
                f.index = i;
                out.push_wait(f);
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(300));
        };
        push_range(0, 2000);  // warm-up
        before = allocations();
        push_range(2000, 12000);
        after = allocations();
    }
    std::uint64_t before = 0, after = 0;

private:
    Motion motion_;
    stream::StreamSetup setup_;
};

// Counts the continuous outputs' ticks and the gestures seen on.
struct TickCounter final : stream::Sink {
    std::int64_t ticks = 0, on = 0;
    void trigger(const stream::Trigger&, const Pattern&, double) override {}
    void continuous(const stream::Continuous& c, std::span<const Pattern>) override {
        ++ticks;
        for (const stream::PatternProgress& p : c.patterns) on += p.on;
    }
};

// With the continuous outputs on (every pattern's progress at 60 Hz) as well, and the
// templates exhaustive or gated by their keyframes (their history ring, their catch-up).
class NoAllocation : public ::testing::TestWithParam<TemplateGating> {};
TEST_P(NoAllocation, PerFrameOnceRunning) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 60, 8));
    CaptureSink sink;
    TickCounter ticks;
    stream::PipelineOptions options;
    options.continuous_hz = 60;
    options.gating = GetParam();
    stream::Pipeline pipeline(all_sim_patterns(), {&sink, &ticks}, options);
    BurstSource source(s.motion);
    stream::Summary sum = pipeline.run(source);
    EXPECT_EQ(sum.frames, 12000);
    EXPECT_EQ(ticks.ticks, 12000 / 2);  // 120 fps at 60 Hz
    EXPECT_GT(ticks.on, 0);
    EXPECT_GT(sink.fired.size(), 3u) << "triggers fired during the measured burst too";
    const auto segment_fires = std::count_if(sink.fired.begin(), sink.fired.end(), [](const Fire& f) {
        return f.first >= static_cast<int>(sim_patterns().size()) && f.second >= 2000;
    });
    EXPECT_GT(segment_fires, 3) << "segment patterns fired during the measured burst";
    EXPECT_EQ(source.after - source.before, 0u) << "heap allocations while 10,000 frames went through";
}
INSTANTIATE_TEST_SUITE_P(Stream, NoAllocation, ::testing::Values(TemplateGating::exhaustive, TemplateGating::keyframes),
                         [](const auto& info) {
                             return info.param == TemplateGating::exhaustive ? "exhaustive" : "keyframes";
                         });

// A paced replay that calls itself live: the per-frame stage then drops what finds no room.
class LiveReplay final : public stream::Source {
public:
    LiveReplay(Motion m, double speed) : replay_(std::move(m), speed) {}
    stream::StreamSetup setup() override { return replay_.setup(); }
    bool live() const override { return true; }
    void run(stream::FramePort& out, std::stop_token stop) override { replay_.run(out, stop); }

private:
    drivers::FileReplaySource replay_;
};

// When each tick reached the sinks, to see them arrive as the stream runs.
struct TickTimes final : stream::Sink {
    std::vector<std::int64_t> arrival_ns;
    TickTimes() { arrival_ns.reserve(100000); }
    void trigger(const stream::Trigger&, const Pattern&, double) override {}
    void continuous(const stream::Continuous&, std::span<const Pattern>) override {
        arrival_ns.push_back(stream::now_ns());
    }
};

// Continuous outputs on every frame of a live stream through a small event ring: ticks are
// dropped (counted) before any trigger is, and every trigger still comes.
TEST(Stream, ContinuousOutputsNeverCrowdOutTriggers) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 20, 5));
    const std::vector<Pattern> patterns = all_sim_patterns();
    const std::vector<Fire> want = offline_fires(patterns, s.motion);
    ASSERT_GT(want.size(), 3u);
    CaptureSink sink;
    TickTimes ticks;
    stream::PipelineOptions options;
    options.trigger_queue = 128;  // a tick of these patterns is up to 40 events
    options.continuous_hz = 120;  // every frame
    stream::Pipeline pipeline(patterns, {&sink, &ticks}, options);
    LiveReplay source(s.motion, 20);
    const stream::Summary sum = pipeline.run(source);
    std::vector<Fire> got = sink.fired;
    sort_fires(got);
    EXPECT_EQ(got, want);
    EXPECT_EQ(sum.dropped, 0);
    // A tick on every frame of 40 events each overfills the ring when the sinks are slow (a
    // sanitizer build): ticks go first, and some still come.
    EXPECT_GT(ticks.arrival_ns.size(), 0u);
}

// Each tick wakes the sleeping sinks: with no trigger at all in the stream, the ticks still
// arrive as the stream runs (2 s here, a tick every 4 ms), not in a burst at its end.
TEST(Stream, ContinuousTicksArriveWhileTheStreamRuns) {
    sim::SessionSpec spec;
    spec.actions = {sim::Action::walk, sim::Action::jog, sim::Action::hop, sim::Action::walk};
    spec.seed = 12;
    sim::Session s = sim::make_session(spec);
    ASSERT_TRUE(offline_fires(sim_patterns(), s.motion).empty()) << "a stream without triggers";
    TickTimes ticks;
    stream::PipelineOptions options;
    options.continuous_hz = 30;
    stream::Pipeline pipeline(sim_patterns(), {&ticks}, options);
    LiveReplay source(s.motion, s.motion.frames / s.motion.fps / 2.0);  // two seconds
    pipeline.run(source);
    ASSERT_GT(ticks.arrival_ns.size(), 100u);
    std::int64_t widest = 0;
    for (std::size_t i = 1; i < ticks.arrival_ns.size(); ++i)
        widest = std::max(widest, ticks.arrival_ns[i] - ticks.arrival_ns[i - 1]);
    EXPECT_LT(widest, 250'000'000) << "ns between two ticks";
    EXPECT_GT(ticks.arrival_ns.back() - ticks.arrival_ns.front(), 1'000'000'000) << "spread over the run";
}

// A source may hand rows in place for a while (some of their kinematics left to the
// per-frame thread) and then frames one at a time: every frame's joints are its own.
class MixedSource final : public stream::Source {
public:
    explicit MixedSource(Motion m) : motion_(std::move(m)), setup_(setup_for(motion_)) {}
    stream::StreamSetup setup() override { return setup_; }
    bool live() const override { return false; }
    void run(stream::FramePort& out, std::stop_token) override {
        const int in_place = 64;  // 16 blocks of rows: four of them deferred
        for (int i = 0; i < in_place; i += stream::FramePort::kBlock) {
            const float* rows[stream::FramePort::kBlock];
            for (int l = 0; l < stream::FramePort::kBlock; ++l) rows[l] = motion_.frame(i + l);
            out.push_rows_wait(rows, motion_.skeleton.channel_count, i);
        }
        stream::SkeletonFrame f;
        f.channel_count = motion_.skeleton.channel_count;
        for (int i = in_place; i < motion_.frames; ++i) {
            std::copy(motion_.frame(i), motion_.frame(i) + f.channel_count, f.channels.begin());
            f.index = i;
            out.push_wait(f);
        }
    }

private:
    Motion motion_;
    stream::StreamSetup setup_;
};

TEST(Stream, RowsInPlaceThenFramesOneAtATimeGiveTheSearchTriggers) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 60, 42));
    const auto offline = offline_fires(sim_patterns(), s.motion);
    ASSERT_GT(offline.size(), 5u);
    CaptureSink sink;
    stream::Pipeline pipeline(sim_patterns(), {&sink});
    MixedSource source(s.motion);
    pipeline.run(source);
    sort_fires(sink.fired);
    EXPECT_EQ(sink.fired, offline);
}

// A FramePort of one's own gets push_rows_wait for free: the rows copied into frames and
// handed to the block push_wait, whole and in order.
TEST(Stream, DefaultPushRowsHandsTheRowsToPushBlock) {
    struct Recorder final : stream::FramePort {
        bool try_push(stream::SkeletonFrame&) override { return false; }
        bool push_wait(stream::SkeletonFrame&) override { return false; }
        int push_wait(std::span<stream::SkeletonFrame> frames) override {
            for (const auto& f : frames)
                got.emplace_back(f.index, std::vector<float>(f.channels.begin(), f.channels.begin() + f.channel_count));
            return static_cast<int>(frames.size());
        }
        std::vector<std::pair<std::int64_t, std::vector<float>>> got;
    } port;
    const std::vector<std::vector<float>> rows = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
    const float* pointers[] = {rows[0].data(), rows[1].data(), rows[2].data()};
    EXPECT_EQ(port.push_rows_wait(pointers, 3, 40), 3);
    ASSERT_EQ(port.got.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(port.got[i].first, 40 + i);
        EXPECT_EQ(port.got[i].second, rows[i]);
    }
}

TEST(Stream, OscReachesALoopbackReceiver) {
    struct Received {
        std::atomic<int> count{0};
        std::atomic<int> last_frame{-1};
    } got;
    lo_server_thread st = lo_server_thread_new_with_proto(nullptr, LO_UDP, nullptr);
    ASSERT_NE(st, nullptr);
    lo_server_thread_add_method(
        st, "/cue/squat/start", "sif",
        [](const char*, const char*, lo_arg** argv, int, lo_message, void* data) -> int {
            auto* g = static_cast<Received*>(data);
            std::int32_t frame = 0;  // at a 4-byte offset: lo_arg is 8-aligned
            std::memcpy(&frame, argv[1], sizeof frame);
            g->last_frame = frame;
            ++g->count;
            return 0;
        },
        &got);
    lo_server_thread_start(st);
    const std::string port = std::to_string(lo_server_thread_get_port(st));

    sim::SessionSpec spec;
    spec.actions = {sim::Action::squat, sim::Action::walk, sim::Action::squat};
    spec.seed = 31;
    sim::Session s = sim::make_session(spec);
    const std::vector<Pattern> squat_only = {sim_patterns()[0]};
    auto offline = offline_fires(squat_only, s.motion);
    ASSERT_FALSE(offline.empty());
    stream::OscSink osc("127.0.0.1:" + port, {"/cue/{name}/start", {}});
    stream::Pipeline pipeline(squat_only, {&osc});
    drivers::FileReplaySource source(s.motion, 0);
    pipeline.run(source);
    for (int i = 0; i < 100 && got.count < static_cast<int>(offline.size()); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    lo_server_thread_stop(st);
    lo_server_thread_free(st);
    EXPECT_EQ(got.count.load(), static_cast<int>(offline.size()));
    EXPECT_EQ(got.last_frame.load(), offline.back().second);
    EXPECT_EQ(osc.failed(), 0);
}

}  // namespace
}  // namespace kinedex::test

#include "kinedex/drivers/device_source.hpp"
#include "kinedex/sim/sim_device.hpp"

namespace kinedex::test {
namespace {

std::vector<Fire> device_fires(const std::vector<Pattern>& ps, const Motion& m, sim::Faults faults,
                               stream::Summary& sum, sim::SimDeviceCounters& dev) {
    CaptureSink sink;
    stream::Pipeline pipeline(ps, {&sink});
    auto device = std::make_unique<sim::SimDevice>(m, false, 0, faults);
    sim::SimDevice* raw = device.get();
    drivers::DeviceSource source(std::move(device), false);
    sum = pipeline.run(source);
    dev = raw->counters();
    sort_fires(sink.fired);
    return sink.fired;
}

std::int64_t counter(const stream::Summary& s, const std::string& name) {
    for (const auto& [k, v] : s.source_counters)
        if (k == name) return v;
    return -1;
}

TEST(SimDevice, StreamGivesTheTriggersOfReplayWithoutFaults) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 120, 43));
    auto offline = offline_fires(sim_patterns(), s.motion);
    ASSERT_GT(offline.size(), 8u);
    stream::Summary sum;
    sim::SimDeviceCounters dev;
    EXPECT_EQ(device_fires(sim_patterns(), s.motion, {}, sum, dev), offline);
    EXPECT_EQ(sum.frames, s.motion.frames);
    EXPECT_EQ(counter(sum, "lost"), 0);
    EXPECT_EQ(counter(sum, "crc_errors"), 0);
}

TEST(SimDevice, KeepsRunningThroughFaultsWithCounters) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 60, 44));
    sim::Faults f;
    f.drop = 0.03, f.duplicate = 0.03, f.reorder = 0.03, f.corrupt = 0.03, f.seed = 5;
    f.disconnect_at_s = 20, f.reconnect_after_s = 0.2;
    stream::Summary sum;
    sim::SimDeviceCounters dev;
    device_fires(sim_patterns(), s.motion, f, sum, dev);
    EXPECT_GT(dev.dropped, 0);
    EXPECT_EQ(counter(sum, "disconnects"), 1);
    EXPECT_EQ(counter(sum, "reconnects"), 1);
    // A duplicated frame whose bytes were also corrupted never arrives twice.
    EXPECT_LE(counter(sum, "duplicates"), dev.duplicated);
    EXPECT_GT(counter(sum, "duplicates"), dev.duplicated / 2);
    EXPECT_GE(counter(sum, "crc_errors"), dev.corrupted / 2)
        << "corrupted frames are caught (a few hit the sync bytes)";
    EXPECT_GE(counter(sum, "lost"), dev.dropped) << "drops and the outage show as sequence gaps";
    EXPECT_GT(sum.frames, s.motion.frames * 8 / 10) << "the stream went on after the faults";
}

TEST(Devices, CommandListsNothingAndSucceedsWithoutDevices) {
    FILE* p = ::popen((std::string(KINEDEX_BINARY) + " devices --json").c_str(), "r");
    char buf[4096] = {};
    std::size_t n = std::fread(buf, 1, sizeof buf - 1, p);
    const int st = ::pclose(p);
    EXPECT_EQ(WEXITSTATUS(st), 0);
    EXPECT_NE(std::string(buf, n).find("\"devices\":"), std::string::npos) << std::string(buf, n);
}

}  // namespace
}  // namespace kinedex::test
