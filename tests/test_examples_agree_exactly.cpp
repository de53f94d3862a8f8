// Examples alone, several performers, the examples agreeing exactly
// (core/offline/examples_alone_choice.hpp, core/offline/motion_features.hpp): a set in which
// every performer left out is found at a distance near 0, and whose template tells the
// examples from themselves at rest (every feature of motion off), replaces the set chosen.
#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>

#include "kinedex/core/offline/examples_alone_choice.hpp"
#include "kinedex/core/offline/motion_features.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

bool is_motion(PatternFeatures set, std::string_view name) {
    for (int f = 0; f < feature_count(set); ++f)
        if (pattern_feature_name(set, f) == name) return (motion_features(set) >> f & 1) != 0;
    ADD_FAILURE() << name << " is not a feature of the set";
    return false;
}

TEST(ExamplesAgreeExactly, MotionFeaturesAreTheSpeedsMotionsTurnsAndGaitsNotThePoses) {
    EXPECT_TRUE(is_motion(PatternFeatures::relational31, "rfoot_fast"));
    EXPECT_TRUE(is_motion(PatternFeatures::relational31, "root_fast"));
    EXPECT_FALSE(is_motion(PatternFeatures::relational31, "rknee_bent"));
    EXPECT_FALSE(is_motion(PatternFeatures::relational31, "rhand_raised"));
    EXPECT_TRUE(is_motion(PatternFeatures::templates39, "hands_approaching"));
    EXPECT_TRUE(is_motion(PatternFeatures::templates39, "lhand_moving_up"));
    EXPECT_FALSE(is_motion(PatternFeatures::templates39, "body_low"));
    EXPECT_TRUE(is_motion(PatternFeatures::gestures20, "turning_left"));
    EXPECT_TRUE(is_motion(PatternFeatures::gestures20, "rhand_waving"));
    EXPECT_FALSE(is_motion(PatternFeatures::gestures20, "rhand_above_head"));
    // Every feature of a gait is one of motion: a body at rest has them all off.
    EXPECT_EQ(motion_features(PatternFeatures::gait12), (PatternCode{1} << 12) - 1);
    EXPECT_EQ(motion_features(PatternFeatures::gait11), (PatternCode{1} << 11) - 1);
}

TEST(ExamplesAgreeExactly, AtRestPosesAreTheHeldStillPosesWithTheFeaturesOfMotionOff) {
    const PatternCode moving = motion_features(PatternFeatures::gestures20);
    const PatternCode pose = ~moving & ((PatternCode{1} << 20) - 1);  // every feature of where the body is
    const std::vector<PatternCode> e = {pose | moving, moving, pose};
    const auto rest = at_rest_poses(e, PatternFeatures::gestures20);
    ASSERT_EQ(rest.size(), 3u);
    EXPECT_EQ(rest[0], std::vector<PatternCode>(3, pose));
    EXPECT_EQ(rest[1], std::vector<PatternCode>(3, 0));
    EXPECT_EQ(rest[2], std::vector<PatternCode>(3, pose));
    EXPECT_TRUE(at_rest_poses({}, PatternFeatures::gait12).empty());
}

ExamplesAloneCandidate candidate(PatternFeatures set, std::vector<float> left_out, std::vector<float> still,
                                 std::vector<float> at_rest, std::size_t specified) {
    std::vector<float> mirror = left_out;  // its own mirror image
    return {set, std::move(left_out), std::move(mirror), std::move(still), std::move(at_rest), specified, {}, 0};
}

// A walk: the 39 tells it from holding still and was kept, at the rule's threshold (0.04 or
// more), where a run's clips lie too. In gait12 every performer left out is at 0.002 or
// less, a steady gait's column held still is the walk itself (0), but at rest it is far
// (0.08): the 12 replaces the 39, its threshold halfway above 0.002 (0.002 x 1.125 + 0.0025).
TEST(ExamplesAgreeExactly, ASetInWhichEveryPerformerLeftOutAgreesExactlyReplacesTheRulesSet) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.01f, 0.03f}, {0.1f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.1f}, 9000),
        candidate(PatternFeatures::gait12, {0.0f, 0.001f, 0.002f}, {0.0f, 0.0f, 0.0f}, {0.08f, 0.08f, 0.09f}, 3000)};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 1u) << r.why;
    EXPECT_TRUE(r.exact);
    EXPECT_NEAR(r.threshold, 0.002f * 1.125f + 0.0025f, 1e-6f);
    EXPECT_LT(r.threshold, kExamplesOnlyThresholds.lo);
    EXPECT_NE(r.why.find("every performer left out agrees exactly in the 12"), std::string::npos) << r.why;
}

// Agreeing exactly is not enough: a kick's 20 (its hands and directions hold) agree
// exactly and lie as near at rest; the 39 stays.
TEST(ExamplesAgreeExactly, ASetThatDoesNotTellTheExamplesFromRestIsNotTaken) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.01f, 0.03f}, {0.1f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.1f}, 2000),
        candidate(PatternFeatures::gestures20, {0.0f, 0.0f, 0.001f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.01f}, 1000)};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 0u) << r.why;
    EXPECT_FALSE(r.exact);
}

// One performer left out beyond kExactMatchDistance and the set does not agree
// exactly; a left-out example the template cannot reach (slower than its warp) does not
// count against it.
TEST(ExamplesAgreeExactly, EveryReachedLeftOutExampleMustLieWithinTheExactMatchDistance) {
    const float inf = std::numeric_limits<float>::infinity();
    const auto with = [&](std::vector<float> gait_left_out) {
        const std::vector<ExamplesAloneCandidate> c = {candidate(PatternFeatures::templates39, {0.01f, 0.01f, 0.03f},
                                                                 {0.1f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.1f}, 9000),
                                                       candidate(PatternFeatures::gait12, std::move(gait_left_out),
                                                                 {0.0f, 0.0f, 0.0f}, {0.08f, 0.08f, 0.09f}, 3000)};
        return choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false).chosen;
    };
    EXPECT_EQ(with({0.0f, 0.001f, 0.02f}), 0u);
    EXPECT_EQ(with({0.0f, 0.001f, inf}), 1u);
    EXPECT_EQ(with({inf, inf, inf}), 0u) << "nothing reached says nothing";
}

// Of two sets that agree exactly, the template checking more entries (more specific).
TEST(ExamplesAgreeExactly, OfTwoSetsThatAgreeExactlyTheOneSpecifyingMoreEntriesIsTaken) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.01f, 0.03f}, {0.1f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.1f}, 9000),
        candidate(PatternFeatures::gait11, {0.0f, 0.0f, 0.001f}, {0.0f, 0.0f, 0.0f}, {0.09f, 0.09f, 0.09f}, 2800),
        candidate(PatternFeatures::gait12, {0.0f, 0.0f, 0.001f}, {0.0f, 0.0f, 0.0f}, {0.08f, 0.08f, 0.08f}, 3100)};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 2u) << r.why;
}

// Bandai Namco's walk from examples alone, each style left out in turn: in the 39 a run
// lies within its threshold (F1 0.577 before); gait12's walk agrees exactly across styles
// and rejects the runs (quick steps, flight).
TEST(ExamplesAgreeExactly, TheGameRigsWalkIsLearnedInGaitTwelveAndRejectsTheRuns) {
    KINEDEX_REQUIRE_DATA();
    const CliRun eval = run_kinedex("eval " + data_dir() + "/bandai2 --examples-only --no-beside --json --class walk");
    ASSERT_EQ(eval.status, 0) << eval.err;
    const auto j = nlohmann::json::parse(eval.out);
    const auto& walk = j["classes"]["walk"];
    EXPECT_EQ(walk["feature_sets"].get<std::string>(), "12 12 12 12 12 12 12");
    EXPECT_GE(walk["f1"].get<double>(), 0.9);
}

}  // namespace
}  // namespace kinedex::test
