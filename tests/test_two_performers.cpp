// Learning from two performers' examples with negatives (core/offline/two_performer_choice.hpp):
// of the F1-best cut and the cuts one clip from it, the one with the most room up to the next
// distance is the threshold, and every candidate is judged at it.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "kinedex/core/offline/eval_clips.hpp"
#include "kinedex/core/offline/mirror.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/offline/two_performer_choice.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

// The F1-best cut keeps an example (0.050) a hair below a negative (0.052); the cut one
// clip from it with that example missed has room from 0.015 up to 0.050, more than the
// other cut one clip from it (0.052 let in, up to 0.060).
TEST(TwoPerformerThreshold, OneClipFromTheF1BestForTheMostRoom) {
    const std::vector<float> examples = {0.010f, 0.012f, 0.015f, 0.050f}, negatives = {0.052f, 0.060f};
    EXPECT_FLOAT_EQ(choose_threshold(examples, negatives), 0.051f);  // the F1-best cut, for contrast
    EXPECT_FLOAT_EQ(two_performer_threshold(examples, negatives), 0.5f * (0.015f + 0.050f));
}

// A cut two clips from the F1-best is never taken, however much room: here the cut below
// the two far examples (0.012 up to 0.060) against the F1-best at 0.061 (up to 0.063).
TEST(TwoPerformerThreshold, TwoClipsFromTheF1BestAreNotTaken) {
    const std::vector<float> examples = {0.010f, 0.012f, 0.060f, 0.061f}, negatives = {0.063f, 0.064f};
    EXPECT_FLOAT_EQ(two_performer_threshold(examples, negatives), 0.5f * (0.061f + 0.063f));
}

// A negative let in is one clip, as an example missed: the F1-best cut (0.020, room up to
// 0.030) gives way to the cut that lets in the negative at 0.030 (room up to 0.100); the
// one letting in both negatives is two clips away.
TEST(TwoPerformerThreshold, ANegativeLetInIsOneClip) {
    const std::vector<float> examples = {0.010f, 0.020f}, negatives = {0.030f, 0.100f};
    EXPECT_FLOAT_EQ(two_performer_threshold(examples, negatives), 0.5f * (0.030f + 0.100f));
}

// The anchor is the F1-best cut, not the cut with the fewest clips wrong: with many
// negatives among the examples the fewest wrong (two) is the lowest cut, which finds one
// example of three.
TEST(TwoPerformerThreshold, TheAnchorIsTheF1BestCutNotTheFewestWrong) {
    const std::vector<float> examples = {0.25f, 0.5f, 0.75f}, negatives = {0.3f, 0.35f, 0.4f, 0.6f, 0.65f};
    // F1-best: every example found, all five negatives in (F1 6/11, five wrong).
    EXPECT_FLOAT_EQ(choose_threshold(examples, negatives), 0.5f * (0.75f + 0.75f * 1.25f + 0.005f));
    // One clip from it: 0.65 (one example fewer; room 0.1) or 0.75 itself (room 0.1925).
    EXPECT_FLOAT_EQ(two_performer_threshold(examples, negatives), choose_threshold(examples, negatives));
}

// Of cuts with the same room the lower is kept; past the largest distance the room is a
// quarter of it and 0.005, as choose_threshold's.
TEST(TwoPerformerThreshold, ATieKeepsTheLowerCutAndPastTheLastDistanceAsChooseThreshold) {
    const std::vector<float> examples = {0.25f, 0.5f}, negatives = {0.75f};
    // Cuts: 0.25 (one example fewer, room 0.25), 0.5 (F1-best, room 0.25), 0.75 (one
    // negative more, room 0.1925).
    EXPECT_FLOAT_EQ(two_performer_threshold(examples, negatives), 0.375f);
    const std::vector<float> alone = {0.010f, 0.012f}, none = {};
    EXPECT_FLOAT_EQ(two_performer_threshold(alone, none), choose_threshold(alone, none));
}

// Two sim performers' actions, each learned in the 31 with every feature against the
// others: the pattern's threshold is the two-performer cut over its examples' left-out
// distances and the negatives' (and, when they are negatives, the examples' mirror images')
// distances to it, and its line says so. (Sim's actions lie far apart, so here that cut is
// also the F1-best one; the real-data test below tells the two apart.)
TEST(TwoPerformerThreshold, LearnWritesTheCutOverTheWrittenDistances) {
    std::vector<ClipColumns> columns;
    std::vector<std::string> performer;
    std::vector<sim::Action> action;
    for (const std::uint64_t seed : {1u, 2u}) {
        const sim::Session session = sim::make_session(sim::spec_for_duration(sim::all_actions(), 30, seed));
        const RigMap rig = map_rig(session.motion.skeleton, "sim");
        const Poses poses = compute_poses(session.motion, rig);
        const std::vector<PatternCode> r31 =
            relational_codes(compute_features(poses, rest_body_units(session.motion.skeleton, rig)));
        const int k = decimation_for(session.motion.fps);
        for (const sim::Label& l : session.labels) {
            const auto n = static_cast<std::size_t>(l.end - l.start), at = static_cast<std::size_t>(l.start);
            columns.push_back({decimate(std::span(r31).subspan(at, n), k)});
            performer.push_back("seed" + std::to_string(seed));
            action.push_back(l.action);
        }
    }
    int learned = 0;
    for (const sim::Action a : sim::all_actions()) {
        std::vector<LearnClip> examples, negatives;
        for (std::size_t i = 0; i < columns.size(); ++i)
            (action[i] == a ? examples : negatives).push_back({&columns[i], performer[i]});
        if (examples.size() < 2) continue;
        Pattern p;
        LearnChoice choice;
        LearnTemplateJob job;
        job.name = sim::action_name(a);
        job.examples = examples;
        job.negatives = negatives;
        job.options.features = PatternFeatures::relational31;
        job.options.choose_region = false;
        job.pattern = &p;
        job.choice = &choice;
        job.Run();
        if (choice.performers != 2) continue;  // the action in one session only
        EXPECT_NE(choice.why.find("of the F1-best cut and those 1 clip from it, the one with the most room"),
                  std::string::npos)
            << choice.why;
        const MotionTemplate& t = tmpl(p);
        std::vector<float> neg;
        for (const LearnClip& n : negatives) neg.push_back(min_distance(t, (*n.columns)[0]));
        if (choice.mirror_negatives)
            for (const LearnClip& e : examples) {
                std::vector<PatternCode> m = (*e.columns)[0];
                for (PatternCode& code : m) code = mirror_code(PatternFeatures::relational31, code);
                neg.push_back(min_distance(t, m));
            }
        EXPECT_EQ(t.threshold, two_performer_threshold(t.example_distances, neg)) << job.name;
        ++learned;
    }
    EXPECT_GT(learned, 5);
}

// HDM05's lie-downs of two actors (bd, dg) against their other classes, learned with every
// choice open: the written threshold is the two-performer cut over the written distances,
// and here that is not the F1-best cut (whose edge is one take's left-out distance).
TEST(TwoPerformerThreshold, HDM05LieDownOfTwoActorsIsCutWithTheMostRoom) {
    KINEDEX_REQUIRE_DATA();
    const std::string dir = data_dir() + "/hdm05";
    const RunJobs serially = [](std::span<const std::function<void()>> jobs) {
        for (const auto& j : jobs) j();
    };
    const std::vector<EvalClip> clips = read_eval_clips(dir, labels_files_of(dir), serially);
    std::vector<LearnClip> examples, negatives;
    for (const EvalClip& c : clips)
        if (c.actor == "bd" || c.actor == "dg")
            (c.cls == "lieDownFloor" ? examples : negatives).push_back({&c.columns, c.actor});
    ASSERT_EQ(examples.size(), 8u);
    Pattern p;
    LearnChoice choice;
    LearnTemplateJob job;
    job.name = "lieDownFloor";
    job.examples = examples;
    job.negatives = negatives;
    job.pattern = &p;
    job.choice = &choice;
    job.Run();
    EXPECT_EQ(choice.performers, 2u);
    ASSERT_FALSE(choice.mirror_negatives);
    const MotionTemplate& t = tmpl(p);
    std::vector<float> neg;
    for (const LearnClip& n : negatives) {
        const std::span<const PatternCode> c = columns_in(*n.columns, t.features);
        neg.push_back(min_distance(t, {c.begin(), c.end()}));
    }
    EXPECT_EQ(t.threshold, two_performer_threshold(t.example_distances, neg)) << choice.why;
    EXPECT_NE(t.threshold, choose_threshold(t.example_distances, neg)) << choice.why;
}

}  // namespace
}  // namespace kinedex::test
