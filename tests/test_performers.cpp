// Several performers in one stream (Source::performers): each body through a stage of its
// own, its triggers and continuous outputs tagged with its name, the same as a replay of
// that performer alone; no allocation per frame once running; the bound on performers.
#include <gtest/gtest.h>
#include <lo/lo.h>
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "kinedex/core/offline/motion_setup.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/error.hpp"
#include "kinedex/drivers/xsens_source.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/udp_sender.hpp"
#include "kinedex/sim/xsens_performer.hpp"
#include "kinedex/stream/json_sink.hpp"
#include "kinedex/stream/osc_sink.hpp"
#include "kinedex/stream/performer_batch.hpp"
#include "kinedex/stream/pipeline.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/live_fixtures.hpp"
#include "tests/stream_fixtures.hpp"

namespace kinedex::test {
namespace {

// Two (or more) sim performers' motions, their frames interleaved one by one as a tracker
// that carries several bodies sends them. Each performer has a body of its own (the
// sessions' seeds give each its size). Between two bursts the allocation counter is read.
// With late_at, the bodies after the first are first heard at that frame (the source keeps
// room for them: Source::performer_slots), each from its own first frame on.
class TwoBodySource final : public stream::Source {
public:
    TwoBodySource(std::vector<Motion> bodies, std::vector<std::string> names, int claimed = -1)
        : bodies_(std::move(bodies)), names_(std::move(names)), claimed_(claimed) {
        for (std::size_t k = 0; k < names_.size() && k < fixed_names_.size(); ++k) fixed_names_[k].assign(names_[k]);
    }
    stream::StreamSetup setup() override { return setup_for(bodies_[0]); }
    int performers() const override {
        return claimed_ >= 0 ? claimed_ : late_at > 0 ? 1 : static_cast<int>(bodies_.size());
    }
    int performer_slots() const override { return late_at > 0 ? static_cast<int>(bodies_.size()) : performers(); }
    stream::StreamSetup performer_setup(int k) override { return setup_for(bodies_[static_cast<std::size_t>(k)]); }
    std::string performer_name(int k) const override { return names_[static_cast<std::size_t>(k)]; }
    // As a network source answers it: from fixed room, no allocation.
    stream::PerformerName fixed_performer_name(int k) const override {
        return fixed_names_[static_cast<std::size_t>(k)];
    }
    bool live() const override { return false; }
    void run(stream::FramePort& out, std::stop_token) override {
        stream::SkeletonFrame f;
        int frames = 0;
        for (std::size_t k = 0; k < bodies_.size(); ++k) frames = std::max(frames, start_of(k) + bodies_[k].frames);
        for (int i = 0; i < frames; ++i) {
            if (i == hook_at && hook) hook();
            if (i == warm_up) {
                std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the pipeline drains the warm-up
                before = allocations();
            }
            for (std::size_t k = 0; k < bodies_.size(); ++k) {
                const Motion& m = bodies_[k];
                const int at = i - start_of(k);
                if (at < 0 || at >= m.frames) continue;
                f.performer = static_cast<std::int32_t>(k) + extra_index;
                f.channel_count = m.skeleton.channel_count;
                std::copy(m.frame(at), m.frame(at) + f.channel_count, f.channels.begin());
                f.index = at;
                out.push_wait(f);
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        after = allocations();
    }
    int warm_up = 1000;
    int hook_at = -1;            // before this frame's bodies are pushed, hook() is called
    std::function<void()> hook;  // (on the source's thread: the pipeline waits meanwhile)
    int extra_index = 0;         // added to every frame's performer (a frame of no performer)
    int late_at = 0;             // > 0: the bodies after the first are first heard at this frame
    std::uint64_t before = 0, after = 0;

private:
    int start_of(std::size_t k) const { return k == 0 ? 0 : late_at; }
    std::vector<Motion> bodies_;
    std::vector<std::string> names_;
    std::array<stream::PerformerName, stream::kMaxPerformers> fixed_names_{};
    int claimed_;
};

// A trigger as the sink took it: the performer's name in fixed room (taking it allocates
// nothing, whatever the name's length).
struct Tagged {
    stream::PerformerName name;
    int pattern;
    std::int64_t frame;
    std::string_view performer() const { return name.view(); }
    bool operator==(const Tagged& o) const {
        return performer() == o.performer() && pattern == o.pattern && frame == o.frame;
    }
    bool operator<(const Tagged& o) const {
        return std::tuple(performer(), frame, pattern) < std::tuple(o.performer(), o.frame, o.pattern);
    }
};

class TaggedSink final : public stream::Sink {
public:
    TaggedSink() { fired.reserve(100000); }
    void trigger(const stream::Trigger& t, const Pattern&, double) override {
        fired.push_back({stream::PerformerName(t.performer), t.pattern, t.frame});
    }
    void continuous(const stream::Continuous& c, std::span<const Pattern>) override {
        ++ticks;
        if (c.performer == b_name) ++ticks_b;
    }
    std::string b_name = "B";  // whose continuous outputs ticks_b counts
    std::vector<Tagged> fired;
    std::int64_t ticks = 0, ticks_b = 0;
};

std::vector<Fire> fires_of(const std::vector<Tagged>& all, const std::string& performer) {
    std::vector<Fire> out;
    for (const Tagged& t : all)
        if (t.performer() == performer) out.emplace_back(t.pattern, t.frame);
    sort_fires(out);
    return out;
}

Motion sim_motion(std::uint64_t seed, double seconds) {
    return sim::make_session(sim::spec_for_duration(sim::all_actions(), seconds, seed)).motion;
}

TEST(Performers, EachFiresItsOwnTriggersTaggedAndAsAReplayOfItAlone) {
    const Motion a = sim_motion(11, 40), b = sim_motion(12, 30);
    ASSERT_NE(a.frames, b.frames);
    const std::vector<Pattern> ps = all_sim_patterns();
    TaggedSink sink;
    stream::Pipeline pipeline(ps, {&sink});
    TwoBodySource source({a, b}, {"A", "B"});
    const stream::Summary sum = pipeline.run(source);
    EXPECT_EQ(sum.frames, a.frames + b.frames);
    EXPECT_EQ(sum.dropped, 0);
    const std::vector<Fire> alone_a = replay_fires(ps, a), alone_b = replay_fires(ps, b);
    EXPECT_GT(alone_a.size(), 5u);
    EXPECT_GT(alone_b.size(), 5u);
    EXPECT_EQ(fires_of(sink.fired, "A"), alone_a);
    EXPECT_EQ(fires_of(sink.fired, "B"), alone_b);
    EXPECT_EQ(sink.fired.size(), alone_a.size() + alone_b.size()) << "every trigger carries one of the names";
}

// Who fired what by name: the patterns change with a swap. It keeps each trigger's
// pattern index and the patterns' generation (copying a name may allocate), named after
// the run (named()).
class NamedSink final : public stream::Sink {
public:
    struct Named {
        std::string performer, pattern;
        std::int64_t frame;
        bool operator==(const Named&) const = default;
    };
    NamedSink() { indexed_.reserve(100000); }
    void trigger(const stream::Trigger& t, const Pattern&, double) override {
        indexed_.push_back({t.performer == "A"   ? 0
                            : t.performer == "B" ? 1
                                                 : -1,
                            t.pattern, t.frame, changes.load(std::memory_order_relaxed)});
    }
    void patterns_changed(std::span<const Pattern> ps) override {
        changes.fetch_add(1);
        patterns = ps.size();
    }
    // generations[g]: the patterns after g swaps.
    std::vector<Named> named(const std::vector<const std::vector<Pattern>*>& generations) const {
        std::vector<Named> out;
        for (const Indexed& i : indexed_)
            out.push_back(
                {i.performer == 0   ? "A"
                 : i.performer == 1 ? "B"
                                    : "?",
                 (*generations[static_cast<std::size_t>(i.generation)])[static_cast<std::size_t>(i.pattern)].name,
                 i.frame});
        return out;
    }
    std::atomic<int> changes{0};
    std::size_t patterns = 0;

private:
    struct Indexed {
        int performer, pattern;
        std::int64_t frame;
        int generation;
    };
    std::vector<Indexed> indexed_;
};

// One performer's fires of the patterns named in `ps`, from frame `from` on, by frame then name.
std::vector<std::pair<std::int64_t, std::string>> fires_named(const std::vector<NamedSink::Named>& all,
                                                              const std::string& performer,
                                                              const std::vector<Pattern>& ps, std::int64_t from) {
    std::vector<std::pair<std::int64_t, std::string>> out;
    for (const auto& f : all)
        if (f.performer == performer && f.frame >= from &&
            std::any_of(ps.begin(), ps.end(), [&](const Pattern& p) { return p.name == f.pattern; }))
            out.emplace_back(f.frame, f.pattern);
    std::sort(out.begin(), out.end());
    return out;
}
std::vector<std::pair<std::int64_t, std::string>> fires_named(const std::vector<Fire>& fires,
                                                              const std::vector<Pattern>& all,
                                                              const std::vector<Pattern>& ps, std::int64_t from) {
    std::vector<NamedSink::Named> named;
    for (const auto& [p, f] : fires) named.push_back({"", all[static_cast<std::size_t>(p)].name, f});
    return fires_named(named, "", ps, from);
}

// A live swap with two bodies (kinedex serve's Learn with two performers): the new set
// reaches both performers' stages at once, each with state of its own, and each performer
// fires the added patterns as a replay of it alone with them would; the first set's
// patterns go on throughout. Once the swap is through, two performers' frames allocate
// nothing (the per-frame thread's own swap is counted in PatternSwap.TwoPerformers...).
TEST(Performers, ASwapReachesEveryPerformerEachFiringAsAReplayOfItAlone) {
    const Motion a = sim_motion(51, 60), b = sim_motion(52, 45);
    const std::vector<Pattern> all = all_sim_patterns();
    std::vector<Pattern> first, added;  // a third of the names left out of the first set
    {
        std::vector<std::string> names;
        for (const Pattern& p : all) names.push_back(p.name);
        std::sort(names.begin(), names.end());
        names.erase(std::unique(names.begin(), names.end()), names.end());
        for (const Pattern& p : all)
            ((std::lower_bound(names.begin(), names.end(), p.name) - names.begin()) % 3 == 1 ? added : first)
                .push_back(p);
    }
    ASSERT_FALSE(added.empty());
    NamedSink sink;
    stream::PipelineOptions options;
    options.swap_history_s = 8;
    stream::Pipeline pipeline(first, {&sink}, options);
    TwoBodySource source({a, b}, {"A", "B"});
    const int at = b.frames / 3;
    source.hook_at = at;
    source.warm_up = at + 200;
    source.hook = [&] {
        const auto t0 = std::chrono::steady_clock::now();
        ASSERT_TRUE(pipeline.swap_patterns(all)) << "swapping is on with two performers";
        while (sink.changes.load() == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20))
            std::this_thread::yield();
    };
    const stream::Summary sum = pipeline.run(source);
    EXPECT_EQ(sum.swaps, 1);
    EXPECT_EQ(sink.changes.load(), 1) << "the sinks told once, for both performers";
    EXPECT_EQ(sink.patterns, all.size());
    EXPECT_EQ(sum.dropped, 0);
    const std::vector<Fire> alone_a = offline_fires(all, a), alone_b = offline_fires(all, b);
    const std::vector<NamedSink::Named> fired = sink.named({&first, &all});
    for (const auto& [name, alone] : {std::pair{std::string("A"), &alone_a}, std::pair{std::string("B"), &alone_b}}) {
        SCOPED_TRACE("performer " + name);
        EXPECT_EQ(fires_named(fired, name, added, at), fires_named(*alone, all, added, at))
            << "the added patterns from the swap on, as a replay of this performer alone with them";
        EXPECT_FALSE(fires_named(fired, name, added, at).empty());
        EXPECT_EQ(fires_named(fired, name, first, 0), fires_named(*alone, all, first, 0))
            << "the first set's patterns throughout";
    }
    EXPECT_EQ(source.after - source.before, 0u) << "heap allocations of two performers' frames after the swap";
}

TEST(Performers, PerFrameThreadAllocatesNothingOnceRunning) {
    const std::vector<Pattern> ps = all_sim_patterns();
    TaggedSink sink;
    stream::PipelineOptions options;
    options.continuous_hz = 60;
    stream::Pipeline pipeline(ps, {&sink}, options);
    TwoBodySource source({sim_motion(21, 60), sim_motion(22, 60)}, {"A", "B"});
    const stream::Summary sum = pipeline.run(source);
    EXPECT_GT(sum.frames, 12000);
    EXPECT_GT(sink.ticks_b, 1000) << "performer B's continuous outputs come tagged";
    const auto after_warm_up =
        std::count_if(sink.fired.begin(), sink.fired.end(), [](const Tagged& t) { return t.frame > 1000; });
    EXPECT_GT(after_warm_up, 6) << "triggers fired while the allocations were counted";
    EXPECT_EQ(source.after - source.before, 0u) << "heap allocations while two performers' frames went through";
}

// A late performer's name past the string's small-string room (copying it as a std::string
// would allocate).
constexpr const char* kLongLateName = "B_a_performer_with_a_long_name";

TEST(Performers, ABodyFirstHeardLateIsTakenInAndFiresAsAReplayOfItAlone) {
    const Motion a = sim_motion(61, 50), b = sim_motion(62, 30);
    const int late_at = a.frames / 4;
    const std::vector<Pattern> ps = all_sim_patterns();
    TaggedSink sink;
    sink.b_name = kLongLateName;
    stream::PipelineOptions options;
    options.continuous_hz = 30;
    stream::Pipeline pipeline(ps, {&sink}, options);
    TwoBodySource source({a, b}, {"A", kLongLateName});
    source.late_at = late_at;
    source.warm_up = late_at;  // the allocations counted from the late body's first frame on
    const stream::Summary sum = pipeline.run(source);
    EXPECT_EQ(sum.frames, a.frames + b.frames);
    EXPECT_EQ(sum.dropped, 0);
    const std::vector<Fire> alone_a = replay_fires(ps, a), alone_b = replay_fires(ps, b);
    ASSERT_GT(alone_b.size(), 3u);
    EXPECT_EQ(fires_of(sink.fired, kLongLateName), alone_b)
        << "the late body's triggers, named, as a replay of it alone";
    std::vector<Fire> a_all = fires_of(sink.fired, "A");
    for (const Fire& f : fires_of(sink.fired, "")) a_all.push_back(f);
    sort_fires(a_all);
    EXPECT_EQ(a_all, alone_a) << "the first body's, unnamed while it was alone, named from the late one's on";
    for (const Tagged& t : sink.fired)
        if (t.performer().empty()) {
            EXPECT_LT(t.frame, late_at + 10) << "A unnamed only before B came";
        }
    EXPECT_GT(sink.ticks_b, 100) << "the late body's continuous outputs come named";
    EXPECT_EQ(source.after - source.before, 0u) << "heap allocations taking the late body in and after";
}

TEST(Performers, MoreThanTheMostIsRefusedAndAFrameOfNoPerformerIsCounted) {
    const std::vector<Pattern> ps = all_sim_patterns();
    TaggedSink sink;
    stream::Pipeline pipeline(ps, {&sink});
    {
        TwoBodySource source({sim_motion(31, 5), sim_motion(32, 5)}, {"A", "B"}, stream::kMaxPerformers + 1);
        EXPECT_THROW(pipeline.run(source), Error);
    }
    const Motion a = sim_motion(31, 5), b = sim_motion(32, 5);
    TwoBodySource source({a, b}, {"A", "B"});
    source.extra_index = 1;  // A's frames go to performer 1 (B's stage), B's to 2, a performer the stream has not
    const stream::Summary sum = pipeline.run(source);
    EXPECT_EQ(sum.dropped, b.frames) << "the frames of no performer are dropped and counted";
    EXPECT_EQ(sum.frames, a.frames);
}

TEST(Performers, OnePerformerCarriesNoName) {
    const std::vector<Pattern> ps = all_sim_patterns();
    TaggedSink sink;
    stream::Pipeline pipeline(ps, {&sink});
    TwoBodySource source({sim_motion(11, 40)}, {"A"});
    pipeline.run(source);
    ASSERT_FALSE(sink.fired.empty());
    for (const Tagged& t : sink.fired) EXPECT_EQ(t.performer(), "");
}

// A name past kMaxPerformerNameBytes is cut where a character starts: "é" is two bytes,
// so 62 ASCII bytes and an "é" end at byte 62, not inside the "é" at 63-64.
TEST(Performers, ALongNameIsCutAtACharactersStart) {
    const std::string ascii(62, 'a');
    const stream::PerformerName cut(ascii + "\xc3\xa9" + "b");
    EXPECT_TRUE(cut.cut());
    EXPECT_EQ(cut.view(), ascii);
    const stream::PerformerName whole(ascii + "b");
    EXPECT_FALSE(whole.cut());
    EXPECT_EQ(whole.view(), ascii + "b");
    const stream::PerformerName at_limit(ascii + "b" + "\xc3\xa9");
    EXPECT_TRUE(at_limit.cut());
    EXPECT_EQ(at_limit.view(), ascii + "b");
}

TEST(Performers, BatchSplitKeepsEachPerformersOrder) {
    std::vector<stream::QueuedFrame> batch;
    const int order[] = {1, 0, 2, 1, 1, 0, 2};
    for (int i = 0; i < 7; ++i) {
        stream::PoseFrame p;
        p.index = i;
        p.performer = order[i];
        batch.emplace_back(p);
    }
    stream::PerformerRuns<32> runs;
    runs.split(batch, 3);
    auto indices = [&](int k) {
        std::vector<std::int64_t> out;
        for (const auto& f : runs.run(k)) {
            EXPECT_EQ(stream::performer_of(f), k);
            out.push_back(std::get<stream::PoseFrame>(f).index);
        }
        return out;
    };
    EXPECT_EQ(indices(0), (std::vector<std::int64_t>{1, 5}));
    EXPECT_EQ(indices(1), (std::vector<std::int64_t>{0, 3, 4}));
    EXPECT_EQ(indices(2), (std::vector<std::int64_t>{2, 6}));
}

TEST(Performers, JsonLinesAndOscAddressesCarryThePerformer) {
    std::FILE* out = std::tmpfile();
    stream::JsonLinesSink json(out, true);
    Pattern p;
    p.name = "squat";
    stream::Trigger t{0, 12, 0.1, 0, 0.5f, "dancer \"2\""};
    json.trigger(t, p, 3.0);
    t.performer = {};
    json.trigger(t, p, 3.0);
    std::rewind(out);
    char line[512];
    ASSERT_TRUE(std::fgets(line, sizeof line, out));
    EXPECT_NE(std::string(line).find(R"("trigger": "squat", "performer": "dancer \"2\"", "frame": 12)"),
              std::string::npos)
        << line;
    ASSERT_TRUE(std::fgets(line, sizeof line, out));
    EXPECT_EQ(std::string(line).find("performer"), std::string::npos) << "one performer: no field";
    std::fclose(out);
    EXPECT_EQ(stream::osc_address_for("/show/{performer}/{name}", "kick", "Ana"), "/show/Ana/kick");
    EXPECT_EQ(stream::osc_address_for("/show/{performer}/{name}", "kick", ""), "/show/kick");
    EXPECT_EQ(stream::osc_address_for("/{name}", "kick", ""), "/kick");
}

sim::XsensPerformer mvn_of(const Motion& m) {
    const RigMap rig = map_rig(m.skeleton, m.path);
    return sim::XsensPerformer(sim::VmcPerformer(m, rig, false));
}

// The source's thread with two bodies: each datagram read by both characters' decoders,
// each body numbered by its own clock and pushed, without a heap allocation.
TEST(Performers, TwoMvnCharactersAreReceivedDecodedAndNumberedWithoutAllocating) {
    const sim::XsensPerformer a = mvn_of(sim_motion(41, 5)), b = mvn_of(sim_motion(42, 5));
    drivers::XsensOptions o;
    o.port = 0;
    o.wait_s = 5;
    o.fps = 120;
    o.performers = 2;
    drivers::XsensSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    std::vector<std::vector<std::vector<std::uint8_t>>> frames;
    for (int i = 0; i < 301; ++i) {
        frames.emplace_back();
        for (int k = 0; k < 2; ++k)
            for (auto& d : sim::mvn_pose_datagrams((k == 0 ? a : b).frame(i), static_cast<std::uint32_t>(i),
                                                   static_cast<std::uint32_t>(10000 + i * 1000 / 120), k, 23))
                frames.back().push_back(std::move(d));
    }
    auto send = [&](std::size_t i) {
        for (const auto& d : frames[i]) sender.send(d);
    };
    send(0);
    source.wait_for_sender({});
    ASSERT_EQ(source.performers(), 2);
    EXPECT_EQ(source.performer_name(0), "0");
    EXPECT_EQ(source.performer_name(1), "1");
    EXPECT_EQ(source.performer_setup(1).skeleton.nodes.size(), source.performer_setup(0).skeleton.nodes.size());
    const RunAllocations run = allocations_while_running(source, frames.size(), send);
    EXPECT_GE(run.frames, 301);
    EXPECT_EQ(run.allocations, 0u) << "heap allocations while 300 frames of two bodies were received and decoded";
}

TEST(Performers, OneMvnCharacterAskedForIsOnePerformerAndTheOthersAreCounted) {
    const sim::XsensPerformer a = mvn_of(sim_motion(41, 5));
    drivers::XsensOptions o;
    o.port = 0;
    o.wait_s = 5;
    o.fps = 120;
    o.actor = 1;
    drivers::XsensSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    for (int i = 0; i < 40; ++i)
        for (int k = 0; k < 3; ++k)
            for (const auto& d : sim::mvn_pose_datagrams(a.frame(i), static_cast<std::uint32_t>(i),
                                                         static_cast<std::uint32_t>(10000 + i * 1000 / 120), k, 23))
                sender.send(d);
    source.wait_for_sender({});
    EXPECT_EQ(source.performers(), 1);
    EXPECT_GT(counter(source, "other_characters"), 0);
    EXPECT_EQ(counter(source, "performers"), -1) << "one performer: its counters as before";
}

// Bodies past the most a stream takes are counted (other_bodies), their datagrams read past.
TEST(Performers, MvnCharactersBeyondTheMostAreCounted) {
    const sim::XsensPerformer a = mvn_of(sim_motion(41, 5));
    drivers::XsensOptions o;
    o.port = 0;
    o.wait_s = 5;
    o.fps = 120;
    drivers::XsensSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    std::jthread feeding([&](std::stop_token stop) {
        for (int i = 0; i < 200 && !stop.stop_requested(); ++i) {
            for (int k = 0; k < stream::kMaxPerformers + 2; ++k)
                for (const auto& d : sim::mvn_pose_datagrams(a.frame(i), static_cast<std::uint32_t>(i),
                                                             static_cast<std::uint32_t>(10000 + i * 1000 / 120), k, 23))
                    sender.send(d);
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
    });
    source.wait_for_sender({});
    feeding.request_stop();
    feeding.join();
    EXPECT_EQ(source.performers(), stream::kMaxPerformers);
    EXPECT_EQ(counter(source, "performers"), stream::kMaxPerformers);
    EXPECT_GT(counter(source, "other_bodies"), 0) << "the two characters beyond";
}

// A character first heard once the stream runs is taken in: a spare follower made at the
// opening (making one would allocate on the source's thread) decodes it, numbered by a
// clock of its own, as performer 1, named by its character.
TEST(Performers, AnMvnCharacterFirstHeardWhileRunningIsTakenInWithoutAllocating) {
    const sim::XsensPerformer a = mvn_of(sim_motion(41, 5));
    drivers::XsensOptions o;
    o.port = 0;
    o.wait_s = 5;
    o.fps = 120;
    drivers::XsensSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    std::vector<std::array<std::vector<std::uint8_t>, 2>> frames;  // made before: making them allocates
    for (int i = 0; i < 301; ++i) {
        frames.emplace_back();
        for (int k = 0; k < 2; ++k)
            frames.back()[static_cast<std::size_t>(k)] =
                sim::mvn_pose_datagrams(a.frame(i), static_cast<std::uint32_t>(i),
                                        static_cast<std::uint32_t>(10000 + i * 1000 / 120), k, 23)[0];
    }
    auto send = [&](std::size_t i, bool both) {
        sender.send(frames[i][0]);
        if (both) sender.send(frames[i][1]);
    };
    send(0, false);
    source.wait_for_sender({});
    ASSERT_EQ(source.performers(), 1);
    EXPECT_EQ(source.performer_slots(), stream::kMaxPerformers) << "room for the late, prepared at the opening";
    EXPECT_EQ(source.performer_setup(1).skeleton.nodes.size(), source.performer_setup(0).skeleton.nodes.size())
        << "a late body's stage gets the first one's skeleton";
    const RunAllocations run = allocations_while_running(source, 301, [&](std::size_t i) { send(i, i >= 20); });
    // The run ends once 301 frames of either came: most of each body's.
    EXPECT_GE(run.frames_of[0], 200);
    EXPECT_GE(run.frames_of[1], 150) << "the late character's frames, from its first pose on";
    EXPECT_EQ(run.allocations, 0u);
    EXPECT_EQ(source.performers(), 2);
    EXPECT_EQ(source.performer_name(1), "1");
    EXPECT_EQ(counter(source, "late_bodies"), 1);
    EXPECT_EQ(counter(source, "other_bodies"), 0);
}

// Late characters past the most a stream takes: the first ones taken in, the rest counted.
TEST(Performers, LateMvnCharactersPastTheMostAreCounted) {
    const sim::XsensPerformer a = mvn_of(sim_motion(41, 5));
    drivers::XsensOptions o;
    o.port = 0;
    o.wait_s = 5;
    o.fps = 120;
    drivers::XsensSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    constexpr int kBodies = stream::kMaxPerformers + 2;
    std::vector<std::vector<std::vector<std::uint8_t>>> frames;  // made before: making them allocates
    for (int i = 0; i < 121; ++i) {
        frames.emplace_back();
        for (int k = 0; k < kBodies; ++k)
            frames.back().push_back(sim::mvn_pose_datagrams(a.frame(i), static_cast<std::uint32_t>(i),
                                                            static_cast<std::uint32_t>(10000 + i * 1000 / 120), k,
                                                            23)[0]);
    }
    sender.send(frames[0][0]);
    source.wait_for_sender({});
    ASSERT_EQ(source.performers(), 1);
    const RunAllocations run = allocations_while_running(source, frames.size(), [&](std::size_t i) {
        for (const auto& d : frames[i]) sender.send(d);
    });
    EXPECT_EQ(run.allocations, 0u);
    EXPECT_EQ(source.performers(), stream::kMaxPerformers);
    EXPECT_EQ(counter(source, "late_bodies"), stream::kMaxPerformers - 1);
    EXPECT_GT(counter(source, "other_bodies"), 100) << "the two characters beyond, every datagram of theirs";
    for (int k = 1; k < stream::kMaxPerformers; ++k) EXPECT_GT(run.frames_of[static_cast<std::size_t>(k)], 50);
}

// Both performers' triggers over OSC to a loopback receiver: the address template's
// {performer} and the plain message's last argument name whose each is.
TEST(Performers, OscAddressesAndArgumentsNameThePerformer) {
    struct Received {
        std::atomic<int> a{0}, b{0}, plain_b{0};
    } got;
    lo_server_thread st = lo_server_thread_new_with_proto(nullptr, LO_UDP, nullptr);
    ASSERT_NE(st, nullptr);
    lo_server_thread_add_method(
        st, nullptr, nullptr,
        [](const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* data) -> int {
            auto* g = static_cast<Received*>(data);
            const std::string p = path;
            if (p.starts_with("/show/A/")) ++g->a;
            if (p.starts_with("/show/B/")) ++g->b;
            if (p == "/kinedex/trigger" && argc == 4 && types[3] == 's' &&
                std::strcmp(reinterpret_cast<const char*>(argv[3]), "B") == 0)
                ++g->plain_b;
            return 0;
        },
        &got);
    // The pipeline runs at full speed: a receiver slowed by a loaded machine must not lose a
    // burst of datagrams from its socket's buffer.
    const int fd = lo_server_get_socket_fd(lo_server_thread_get_server(st));
    const int buffer = 8 << 20;
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
    lo_server_thread_start(st);
    const std::string port = std::to_string(lo_server_thread_get_port(st));
    const Motion a = sim_motion(11, 40), b = sim_motion(12, 30);
    const std::vector<Pattern> ps = all_sim_patterns();
    stream::OscSink routed("127.0.0.1:" + port, {"/show/{performer}/{name}", {}});
    stream::OscSink plain("127.0.0.1:" + port, {"", {}});
    TaggedSink sink;
    stream::Pipeline pipeline(ps, {&sink, &routed, &plain});
    TwoBodySource source({a, b}, {"A", "B"});
    pipeline.run(source);
    const auto fired_b = static_cast<int>(fires_of(sink.fired, "B").size());
    const auto fired_a = static_cast<int>(fires_of(sink.fired, "A").size());
    for (int i = 0; i < 500 && got.a + got.b + got.plain_b < fired_a + 2 * fired_b; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    lo_server_thread_stop(st);
    lo_server_thread_free(st);
    EXPECT_GT(fired_b, 3);
    EXPECT_EQ(got.a.load(), fired_a);
    EXPECT_EQ(got.b.load(), fired_b);
    EXPECT_EQ(got.plain_b.load(), fired_b);
}

}  // namespace
}  // namespace kinedex::test
