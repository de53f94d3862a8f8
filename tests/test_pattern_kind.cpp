// The kind of pattern learn writes (core/offline/pattern_kind_choice.hpp): a segment pattern
// where it holds for a performer left out and a template does not, a template otherwise.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/pattern_kind_choice.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/segment_pattern_learning.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/segment_pattern_bank.hpp"
#include "kinedex/stream/online_segmenter.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

constexpr double kFps = 30;  // one frame, one template column
constexpr FeatureCode A = 0b001, B = 0b010, D = 0b011;

// A clip of runs of lower-set vectors (the other sets still), as learn reads it: every
// frame's codes, and the 31's template columns.
struct HandClip {
    std::vector<FrameCodes> codes;
    ClipColumns columns;
    std::string performer;
};

HandClip clip_of(const std::vector<std::pair<FeatureCode, int>>& runs, const std::string& performer) {
    HandClip c;
    for (const auto& [code, frames] : runs)
        for (int i = 0; i < frames; ++i) c.codes.push_back(FrameCodes{code, 0, 0});
    c.columns.resize(1);
    c.columns[0] = decimate(std::span<const FrameCodes>(c.codes), decimation_for(kFps));
    c.performer = performer;
    return c;
}

// The action: A, then both, then B; each performer spends its time differently in the three
// steps (a few frames in one, most of a second in another), take by take a frame apart. Its
// negatives: the same steps in the reverse order, and a step of both alone.
struct Performer {
    std::string name;
    int a, d, b;
};

void add_takes(std::vector<HandClip>& examples, std::vector<HandClip>& negatives, const Performer& p) {
    for (int take = 0; take < 3; ++take) {
        examples.push_back(clip_of({{0, 8}, {A, p.a + take}, {D, p.d}, {B, p.b + take}, {0, 8}}, p.name));
        negatives.push_back(clip_of({{0, 8}, {B, p.b + take}, {D, p.d}, {A, p.a + take}, {0, 8}}, p.name));
        negatives.push_back(clip_of({{0, 8}, {D, p.a + p.d + p.b}, {0, 8}}, p.name));
    }
}

std::vector<LearnClip> learn_clips(const std::vector<HandClip>& clips) {
    std::vector<LearnClip> out;
    for (const HandClip& c : clips) out.push_back({&c.columns, c.performer, c.codes, kFps});
    return out;
}

struct Learned {
    Pattern pattern;
    KindChoice choice;
};

Learned learn(const std::vector<HandClip>& examples, const std::vector<HandClip>& negatives, bool choose = true) {
    const std::vector<LearnClip> ex = learn_clips(examples), neg = learn_clips(negatives);
    Learned out;
    LearnPatternJob job;
    job.name = "step";
    job.examples = ex;
    job.negatives = neg;
    job.choose_kind = choose;
    job.pattern = &out.pattern;
    job.choice = &out.choice;
    EXPECT_TRUE(job.Validate());
    job.Run();
    return out;
}

const std::vector<Performer> kPerformers = {{"p1", 3, 3, 24}, {"p2", 24, 3, 3}, {"p3", 3, 24, 3}, {"p4", 10, 10, 10}};

// Each performer's timing is its own, which a template (warping at most 3 times) does not
// follow from the others' and a segment pattern (a run of any length per element) does:
// left out in turn, the segment pattern finds every example and no negative, and it is
// written; it then finds a fifth performer's steps and none of its negatives.
TEST(PatternKind, TheSegmentPatternIsChosenWhereItHoldsForAPerformerLeftOut) {
    std::vector<HandClip> examples, negatives;
    for (const Performer& p : kPerformers) add_takes(examples, negatives, p);
    const Learned l = learn(examples, negatives);
    ASSERT_TRUE(l.choice.segments_held_out);
    ASSERT_TRUE(l.choice.template_choice.held_out);
    const Counts& seg = *l.choice.segments_held_out;
    const Counts& mt = *l.choice.template_choice.held_out;
    EXPECT_EQ(seg.tp, static_cast<int>(examples.size())) << l.choice.why;
    EXPECT_EQ(seg.fp, 0) << l.choice.why;
    EXPECT_GE(mt.fp + mt.fn, seg.fp + seg.fn + kKindMarginClips) << l.choice.why;
    ASSERT_TRUE(l.choice.segments) << l.choice.why;
    ASSERT_NE(l.pattern.segment_pattern(), nullptr);
    EXPECT_EQ(l.choice.name(), "Sl");
    EXPECT_EQ(l.choice.why.rfind("a segment pattern (lower set", 0), 0u) << l.choice.why;

    std::vector<HandClip> fresh, fresh_negatives;
    add_takes(fresh, fresh_negatives, {"p5", 16, 5, 8});
    auto codes = [](const std::vector<HandClip>& clips) {
        std::vector<std::vector<FrameCodes>> out;
        for (const HandClip& c : clips) out.push_back(c.codes);
        return out;
    };
    const SegmentPattern& sp = *l.pattern.segment_pattern();
    const std::vector<bool> found = clips_hit(sp, codes(fresh), kFps);
    EXPECT_EQ(std::count(found.begin(), found.end(), true), 3);
    const std::vector<bool> false_hits = clips_hit(sp, codes(fresh_negatives), kFps);
    EXPECT_EQ(std::count(false_hits.begin(), false_hits.end(), true), 0);

    // The file learn writes reads back as the same pattern.
    const Pattern back = pattern_from_json("step.json", pattern_to_json(l.pattern));
    ASSERT_NE(back.segment_pattern(), nullptr);
    EXPECT_EQ(back.segment_pattern()->values, sp.values);
    EXPECT_EQ(back.segment_pattern()->mask, sp.mask);
    EXPECT_EQ(clips_hit(*back.segment_pattern(), codes(fresh), kFps), found);
    // And live, as replay and stream run it: the online segmenter's events into the bank,
    // which fires on the fresh performer's steps and on none of its negatives.
    auto fires_live = [&](const HandClip& c) {
        SegmentPatternBank bank({back}, kFps);
        stream::OnlineSegmenter segmenter;
        int fires = 0;
        for (std::size_t f = 0; f < c.codes.size(); ++f)
            segmenter.push(c.codes[f], static_cast<std::int64_t>(f), [&](const stream::SegmentEvent& e) {
                bank.on_segment(e.set, e.code, e.start, [&](int, const Hit&) { ++fires; });
            });
        return fires > 0;
    };
    for (std::size_t i = 0; i < fresh.size(); ++i) EXPECT_EQ(fires_live(fresh[i]), found[i]) << i;
    for (const HandClip& c : fresh_negatives) EXPECT_FALSE(fires_live(c));
}

// Performers that keep the same timing: the template holds for each left out, and it stays
// (a segment pattern must do clearly better to replace it).
TEST(PatternKind, TheTemplateStaysWhereItHolds) {
    std::vector<HandClip> examples, negatives;
    for (const std::string name : {"p1", "p2", "p3"}) add_takes(examples, negatives, {name, 8, 8, 8});
    const Learned l = learn(examples, negatives);
    ASSERT_NE(l.pattern.motion_template(), nullptr) << l.choice.why;
    EXPECT_FALSE(l.choice.segments);
    ASSERT_TRUE(l.choice.template_choice.held_out);
    EXPECT_EQ(l.choice.template_choice.held_out->f1(), 1.0) << l.choice.why;
    EXPECT_NE(l.choice.why.find("a template, not a segment pattern"), std::string::npos) << l.choice.why;
}

// Nothing to leave out (one performer), no negatives, or the kind not chosen: a template,
// the pattern LearnTemplateJob learns.
TEST(PatternKind, WithoutFoldsToMeasureByATemplateByTheRule) {
    std::vector<HandClip> examples, negatives;
    for (const Performer& p : kPerformers) add_takes(examples, negatives, {"", p.a, p.d, p.b});
    Learned one = learn(examples, negatives);
    ASSERT_NE(one.pattern.motion_template(), nullptr);
    EXPECT_NE(one.choice.why.find("by the rule for one performer"), std::string::npos) << one.choice.why;

    examples.clear(), negatives.clear();
    for (const Performer& p : kPerformers) add_takes(examples, negatives, p);
    const Learned alone = learn(examples, {});
    ASSERT_NE(alone.pattern.motion_template(), nullptr);
    EXPECT_FALSE(alone.choice.template_choice.held_out);

    const Learned fixed = learn(examples, negatives, false);
    ASSERT_NE(fixed.pattern.motion_template(), nullptr);
    const std::vector<LearnClip> ex = learn_clips(examples), neg = learn_clips(negatives);
    Pattern p;
    LearnTemplateJob job;
    job.name = "step";
    job.examples = ex;
    job.negatives = neg;
    job.pattern = &p;
    job.Run();
    EXPECT_EQ(fixed.pattern.motion_template()->mt, p.motion_template()->mt);
    EXPECT_EQ(fixed.pattern.motion_template()->threshold, p.motion_template()->threshold);
}

// `kinedex learn --kind auto`, from three sim performers' labelled sessions: it says
// which kind it chose and why, and the file it writes fires in `replay` where `search` of an
// index finds it.
TEST(PatternKind, LearnSaysWhichKindAndItsFileRoundTripsThroughReplay) {
    const std::filesystem::path dir = scratch_dir("pattern_kind_learn");
    std::ofstream labels(dir / "labels.tsv");
    labels << "file\tstart\tend\tlabel\tactor\n";
    for (const int seed : {3, 9, 13}) {
        const std::string bvh = fmt::format("perf{}.bvh", seed);
        const CliRun r = run_kinedex(
            fmt::format("sim -o {} --seed {} --seconds 20 --actions squat,jump,walk,clap", (dir / bvh).string(), seed));
        ASSERT_EQ(r.status, 0) << r.err;
        std::ifstream in(dir / fmt::format("perf{}.labels.tsv", seed));
        std::string line;
        std::getline(in, line);
        while (std::getline(in, line)) {
            std::stringstream fields(line);
            std::string action, start, end;
            fields >> action >> start >> end;
            labels << bvh << '\t' << start << '\t' << end << '\t' << action << "\tperf" << seed << '\n';
        }
    }
    labels.close();
    const std::string pattern = (dir / "squat.json").string(), show = (dir / "show.bvh").string();
    const CliRun learned = run_kinedex("learn --kind auto --name squat -o " + pattern + " --labels " +
                                       (dir / "labels.tsv").string() + " --class squat");
    // Learn's default is a template, with no word on the kind.
    const CliRun plain = run_kinedex("learn --name squat -o " + (dir / "plain.json").string() + " --labels " +
                                     (dir / "labels.tsv").string() + " --class squat");
    ASSERT_EQ(plain.status, 0) << plain.err;
    EXPECT_EQ(plain.out.find("segment pattern"), std::string::npos) << plain.out;
    ASSERT_EQ(learned.status, 0) << learned.err;
    const std::size_t chosen = learned.out.find("\nchosen: ");
    ASSERT_NE(chosen, std::string::npos) << learned.out;
    const std::string why = learned.out.substr(chosen);
    EXPECT_NE(
        why.find("a template, not a segment pattern: each of 3 performers left out in turn, the segment pattern ("),
        std::string::npos)
        << why;
    EXPECT_EQ(std::count(why.begin() + 1, why.end(), '\n'), 1) << "one line";
    ASSERT_EQ(run_kinedex("sim -o " + show + " --seed 77 --seconds 20 --actions squat,jump,walk").status, 0);
    const CliRun replay = run_kinedex("replay " + show + " --patterns " + pattern + " --speed max --json");
    ASSERT_EQ(replay.status, 0) << replay.err;
    const std::string db = (dir / "show.kdx").string();
    ASSERT_EQ(run_kinedex("index -o " + db + " " + show).status, 0);
    const CliRun search = run_kinedex("search " + db + " " + pattern + " --json");
    ASSERT_EQ(search.status, 0) << search.err;
    std::vector<long> fired, found;
    std::stringstream lines(replay.out);
    for (std::string line; std::getline(lines, line);)
        if (const auto j = nlohmann::json::parse(line); j.contains("trigger")) fired.push_back(j["frame"]);
    const nlohmann::json hits = nlohmann::json::parse(search.out);
    for (const auto& h : hits["hits"]) found.push_back(h["fire"]);
    std::sort(fired.begin(), fired.end());
    std::sort(found.begin(), found.end());
    EXPECT_FALSE(fired.empty());
    EXPECT_EQ(fired, found);
}

}  // namespace
}  // namespace kinedex::test
