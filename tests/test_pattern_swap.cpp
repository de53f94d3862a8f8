// Patterns swapped into a running stream (FrameStage::use, Pipeline::swap_patterns): the
// patterns in both sets fire exactly as without the swap, the new ones fire from the swap
// on as if they had run from the start, and the per-frame thread allocates nothing doing it.
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "kinedex/core/offline/motion_setup.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/stream/frame_stage.hpp"
#include "kinedex/stream/performer_batch.hpp"
#include "kinedex/stream/pipeline.hpp"
#include "kinedex/stream/trigger_fanout.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/stream_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using NamedFire = std::pair<std::string, std::int64_t>;  // (pattern name, frame)

std::vector<NamedFire> named(const std::vector<Fire>& fires, const std::vector<Pattern>& ps) {
    std::vector<NamedFire> out;
    for (const auto& [p, f] : fires) out.emplace_back(ps[static_cast<std::size_t>(p)].name, f);
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return std::tie(a.second, a.first) < std::tie(b.second, b.first); });
    return out;
}

std::vector<NamedFire> only(const std::vector<NamedFire>& fires, const std::vector<Pattern>& ps, std::int64_t from) {
    std::vector<NamedFire> out;
    for (const auto& f : fires)
        if (f.second >= from && std::any_of(ps.begin(), ps.end(), [&](const Pattern& p) { return p.name == f.first; }))
            out.push_back(f);
    return out;
}

struct SwapRun {
    std::vector<NamedFire> fires;
    std::uint64_t allocations = 0;  // while swapping and for every frame after (one thread)
};

// A stage fed the motion frame by frame, with `first` until frame `at`, then with `then`.
SwapRun stage_with_swap(const std::vector<Pattern>& first, const std::vector<Pattern>& then, const Motion& m, int at,
                        double history_s) {
    stream::FrameStage stage(first, {.history_s = history_s});
    stage.setup(setup_for(m));
    stream::PatternSet next(then, m.fps);
    stream::StreamKinematics::Context context = stage.kinematics().make_context();
    stream::TriggerFanOut before(stage.bank().membership(), first.size(), m.fps),
        after(next.membership(), then.size(), m.fps);
    std::vector<Fire> fired_before, fired_after;
    fired_before.reserve(10000);
    fired_after.reserve(10000);
    std::uint64_t allocated = 0;
    for (int f = 0; f < m.frames; ++f) {
        stream::QueuedFrame q = stream::PoseFrame{f, 0, {}};
        stage.kinematics().run(m.frame(f), std::get<stream::PoseFrame>(q).joints, context);
        const std::uint64_t a0 = allocations();
        if (f == at) {
            const stream::PatternSet& replaced = stage.use(next);
            EXPECT_EQ(replaced.patterns.size(), first.size());
            EXPECT_EQ(&stage.pattern_set(), &next);
        }
        const bool swapped = f >= at;
        stage.process(std::span(&q, 1), [&](const stream::MatchEvent& e) {
            if (swapped)
                after.add(e,
                          [&](const stream::Trigger& t, std::size_t) { fired_after.emplace_back(t.pattern, t.frame); });
            else
                before.add(
                    e, [&](const stream::Trigger& t, std::size_t) { fired_before.emplace_back(t.pattern, t.frame); });
        });
        if (swapped) allocated += allocations() - a0;
    }
    before.flush([&](const stream::Trigger& t, std::size_t) { fired_before.emplace_back(t.pattern, t.frame); });
    after.flush([&](const stream::Trigger& t, std::size_t) { fired_after.emplace_back(t.pattern, t.frame); });
    SwapRun out{named(fired_before, first), allocated};
    for (const NamedFire& f : named(fired_after, then)) out.fires.push_back(f);
    std::sort(out.fires.begin(), out.fires.end(),
              [](const auto& a, const auto& b) { return std::tie(a.second, a.first) < std::tie(b.second, b.first); });
    return out;
}

// Several performers' stages on one thread, as the pipeline's per-frame thread runs them:
// each fed its own motion frame by frame (interleaved), with `first` until frame `at`, then
// all of them with one set made for them all (a matching each). One SwapRun per performer.
std::vector<SwapRun> stages_with_swap(const std::vector<Pattern>& first, const std::vector<Pattern>& then,
                                      const std::vector<Motion>& motions, int at, double history_s) {
    const std::size_t n = motions.size();
    std::vector<std::unique_ptr<stream::FrameStage>> stages;
    std::vector<double> fps;
    std::vector<stream::StreamKinematics::Context> contexts;
    for (std::size_t k = 0; k < n; ++k) {
        stages.push_back(std::make_unique<stream::FrameStage>(
            first, stream::FrameStageOptions{.history_s = history_s, .performer = static_cast<std::int32_t>(k)}));
        stages.back()->setup(setup_for(motions[k]));
        contexts.push_back(stages.back()->kinematics().make_context());
        fps.push_back(motions[k].fps);
    }
    stream::PatternSet next(then, std::span<const double>(fps));
    std::vector<std::vector<Fire>> before(n), after(n);
    std::vector<std::optional<stream::TriggerFanOut>> fan_before(n), fan_after(n);
    for (std::size_t k = 0; k < n; ++k) {
        before[k].reserve(10000);
        after[k].reserve(10000);
        fan_before[k].emplace(stages[k]->bank().membership(), first.size(), fps[k]);
        fan_after[k].emplace(next.membership(static_cast<int>(k)), then.size(), fps[k]);
    }
    int frames = 0;
    for (const Motion& m : motions) frames = std::max(frames, m.frames);
    std::uint64_t allocated = 0;
    for (int f = 0; f < frames; ++f) {
        const std::uint64_t a0 = allocations();
        if (f == at)
            for (auto& stage : stages) stage->use(next);
        for (std::size_t k = 0; k < n; ++k) {
            if (f >= motions[k].frames) continue;
            stream::QueuedFrame q = stream::PoseFrame{f, 0, {}};
            stages[k]->kinematics().run(motions[k].frame(f), std::get<stream::PoseFrame>(q).joints, contexts[k]);
            const bool swapped = f >= at;
            stages[k]->process(std::span(&q, 1), [&](const stream::MatchEvent& e) {
                EXPECT_EQ(stream::performer_of(e), static_cast<int>(k)) << "an event says whose stage";
                (swapped ? *fan_after[k] : *fan_before[k]).add(e, [&](const stream::Trigger& t, std::size_t) {
                    (swapped ? after[k] : before[k]).emplace_back(t.pattern, t.frame);
                });
            });
        }
        if (f >= at) allocated += allocations() - a0;
    }
    std::vector<SwapRun> out(n);
    for (std::size_t k = 0; k < n; ++k) {
        fan_before[k]->flush(
            [&](const stream::Trigger& t, std::size_t) { before[k].emplace_back(t.pattern, t.frame); });
        fan_after[k]->flush([&](const stream::Trigger& t, std::size_t) { after[k].emplace_back(t.pattern, t.frame); });
        out[k].fires = named(before[k], first);
        for (const NamedFire& nf : named(after[k], then)) out[k].fires.push_back(nf);
        std::sort(out[k].fires.begin(), out[k].fires.end(), [](const auto& a, const auto& b) {
            return std::tie(a.second, a.first) < std::tie(b.second, b.first);
        });
        out[k].allocations = allocated;
    }
    return out;
}

// The sim patterns, all of them, and a first set without a quarter of their names (patterns
// are told apart by name; some names are shared), templates and segment patterns alike.
struct Sets {
    std::vector<Pattern> all = all_sim_patterns(), first, added;
    Sets() {
        std::vector<std::string> names;
        for (const Pattern& p : all) names.push_back(p.name);
        std::sort(names.begin(), names.end());
        names.erase(std::unique(names.begin(), names.end()), names.end());
        for (const Pattern& p : all) {
            const auto i = std::lower_bound(names.begin(), names.end(), p.name) - names.begin();
            (i % 4 == 1 ? added : first).push_back(p);
        }
    }
};

TEST(PatternSwap, PatternsInBothSetsGoOnAndNewOnesFireAsIfTheyHadRunFromTheStart) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 90, 71));
    const Sets sets;
    ASSERT_GE(sets.added.size(), 2u);
    const std::vector<NamedFire> all_along = named(offline_fires(sets.all, s.motion), sets.all);
    ASSERT_GT(only(all_along, sets.added, 0).size(), 4u);
    // Swaps at several frames, some in the middle of an action.
    for (const int at : {s.labels[2].start + 20, s.labels[5].start + 5, s.labels[9].end - 10, s.motion.frames / 2}) {
        SCOPED_TRACE("swap at frame " + std::to_string(at));
        const SwapRun run = stage_with_swap(sets.first, sets.all, s.motion, at, 8.0);
        EXPECT_EQ(only(run.fires, sets.first, 0), only(all_along, sets.first, 0)) << "the first set's patterns go on";
        EXPECT_EQ(only(run.fires, sets.added, at), only(all_along, sets.added, at)) << "the new ones from the swap on";
        EXPECT_EQ(run.allocations, 0u) << "no allocation swapping or after";
    }
}

// Two performers swapped at once, one set made for both: each performer's stage matches
// with its own matching, fed its own history, so that each fires as a replay of its motion
// alone with those patterns would; one thread runs both, allocating nothing swapping or after.
TEST(PatternSwap, TwoPerformersSwappedAtOnceEachFireAsAloneWithoutAllocating) {
    const sim::Session a = sim::make_session(sim::spec_for_duration(sim::all_actions(), 90, 73));
    const sim::Session b = sim::make_session(sim::spec_for_duration(sim::all_actions(), 70, 74));
    const Sets sets;
    const std::vector<NamedFire> alone_a = named(offline_fires(sets.all, a.motion), sets.all);
    const std::vector<NamedFire> alone_b = named(offline_fires(sets.all, b.motion), sets.all);
    for (const int at : {a.labels[3].start + 10, b.labels[4].start + 15}) {
        SCOPED_TRACE("swap at frame " + std::to_string(at));
        const std::vector<SwapRun> runs = stages_with_swap(sets.first, sets.all, {a.motion, b.motion}, at, 8.0);
        ASSERT_EQ(runs.size(), 2u);
        const std::vector<NamedFire>* alone[] = {&alone_a, &alone_b};
        for (std::size_t k = 0; k < 2; ++k) {
            SCOPED_TRACE("performer " + std::to_string(k));
            EXPECT_EQ(only(runs[k].fires, sets.first, 0), only(*alone[k], sets.first, 0)) << "the first set's go on";
            EXPECT_EQ(only(runs[k].fires, sets.added, at), only(*alone[k], sets.added, at)) << "the new ones";
            EXPECT_FALSE(only(runs[k].fires, sets.added, at).empty());
        }
        EXPECT_NE(only(alone_a, sets.added, at), only(alone_b, sets.added, at)) << "two different performances";
        EXPECT_EQ(runs[0].allocations, 0u) << "no allocation swapping both or after";
    }
}

// The history is what carries a match under way across the swap: without it, a swap in the
// middle of an action loses that action's trigger.
TEST(PatternSwap, WithoutHistoryAMatchUnderWayIsLost) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 90, 71));
    const Sets sets;
    const std::vector<NamedFire> all_along = named(offline_fires(sets.all, s.motion), sets.all);
    int lost = 0;
    for (const auto& l : s.labels) {
        const int at = (l.start + l.end) / 2;
        const SwapRun run = stage_with_swap(sets.first, sets.all, s.motion, at, 0.0);
        lost += only(run.fires, sets.first, 0) != only(all_along, sets.first, 0);
    }
    EXPECT_GT(lost, 0);
}

// A source that replays a motion as fast as the pipeline takes it, and at one frame waits
// for a hook (the test's swap) before going on.
class PausingSource final : public stream::Source {
public:
    PausingSource(const Motion& m, int at, std::function<void()> hook) : m_(m), at_(at), hook_(std::move(hook)) {}
    stream::StreamSetup setup() override { return setup_for(m_); }
    bool live() const override { return false; }
    void run(stream::FramePort& out, std::stop_token stop) override {
        stream::SkeletonFrame frame;
        for (int f = 0; f < m_.frames && !stop.stop_requested(); ++f) {
            if (f == at_) hook_();
            frame.index = f;
            frame.channel_count = m_.skeleton.channel_count;
            std::copy_n(m_.frame(f), frame.channel_count, frame.channels.begin());
            out.push_wait(frame);
        }
    }

private:
    const Motion& m_;
    int at_;
    std::function<void()> hook_;
};

class NamingSink final : public stream::Sink {
public:
    void trigger(const stream::Trigger& t, const Pattern& p, double) override { fired.emplace_back(p.name, t.frame); }
    void patterns_changed(std::span<const Pattern> ps) override { changes.push_back(ps.size()); }
    std::vector<NamedFire> fired;
    std::vector<std::size_t> changes;
};

TEST(PatternSwap, ARunningPipelineTakesNewPatternsWithoutStopping) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 90, 72));
    const Sets sets;
    const std::vector<NamedFire> all_along = named(offline_fires(sets.all, s.motion), sets.all);
    const int at = s.motion.frames / 3;
    NamingSink sink;
    stream::PipelineOptions options;
    options.swap_history_s = 8;
    stream::Pipeline pipeline(sets.first, {&sink}, options);
    EXPECT_FALSE(pipeline.swap_patterns(sets.all)) << "no run under way";
    bool taken = false;
    PausingSource source(s.motion, at, [&] {
        ASSERT_TRUE(pipeline.swap_patterns(sets.all));
        for (int i = 0; i < 2000 && pipeline.swaps() == 0; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        taken = pipeline.swaps() == 1;
    });
    const stream::Summary sum = pipeline.run(source);
    EXPECT_TRUE(taken);
    EXPECT_EQ(sum.swaps, 1);
    EXPECT_EQ(sink.changes, std::vector<std::size_t>{sets.all.size()});
    std::sort(sink.fired.begin(), sink.fired.end(),
              [](const auto& a, const auto& b) { return std::tie(a.second, a.first) < std::tie(b.second, b.first); });
    EXPECT_EQ(only(sink.fired, sets.first, 0), only(all_along, sets.first, 0));
    EXPECT_EQ(only(sink.fired, sets.added, at), only(all_along, sets.added, at));
    EXPECT_FALSE(only(sink.fired, sets.added, at).empty());
}

}  // namespace
}  // namespace kinedex::test
