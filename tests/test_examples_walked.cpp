// Examples alone, several performers, the examples walked (core/offline/examples_alone_choice.hpp,
// core/offline/motion_features.hpp): when the examples are a gait and the set chosen cannot
// tell them from the same path walked (every gait feature off), a set whose template requires
// the gait replaces it; and the rule's set's threshold stays below the nearest held-still pose.
#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>

#include "kinedex/core/offline/column_choice.hpp"
#include "kinedex/core/offline/examples_alone_choice.hpp"
#include "kinedex/core/offline/motion_features.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

PatternCode bit_of(PatternFeatures set, std::string_view name) {
    for (int f = 0; f < feature_count(set); ++f)
        if (pattern_feature_name(set, f) == name) return PatternCode{1} << f;
    ADD_FAILURE() << name << " is not a feature of the set";
    return 0;
}

TEST(ExamplesWalked, TravelFeaturesAreTheBodysMovingRelativeToItsFacingNotAHands) {
    const PatternFeatures g = PatternFeatures::gestures20;
    EXPECT_EQ(travel_features(g), bit_of(g, "moving_forward") | bit_of(g, "moving_backward") |
                                      bit_of(g, "moving_left") | bit_of(g, "moving_right"));
    EXPECT_EQ(travel_features(PatternFeatures::gait12), travel_features(g)) << "the same first eight bits";
    // The 39's `rhand_moving_forward` is a hand's motion, not the body's travel.
    EXPECT_EQ(travel_features(PatternFeatures::templates39), 0u);
    EXPECT_EQ(travel_features(PatternFeatures::relational31), 0u);
}

TEST(ExamplesWalked, GaitFeaturesAreHowTheFeetCarryTheBody) {
    const PatternFeatures s = PatternFeatures::gait12;
    EXPECT_EQ(gait_features(s), bit_of(s, "travelling_fast") | bit_of(s, "no_foot_planted") | bit_of(s, "flight") |
                                    bit_of(s, "quick_steps"));
    const PatternFeatures e = PatternFeatures::gait11;
    EXPECT_EQ(gait_features(e), bit_of(e, "travelling_fast") | bit_of(e, "no_foot_planted") | bit_of(e, "flight"));
    for (const PatternFeatures none :
         {PatternFeatures::relational31, PatternFeatures::templates39, PatternFeatures::directional51,
          PatternFeatures::gestures20, PatternFeatures::gestures22})
        EXPECT_EQ(gait_features(none), 0u) << feature_set_name(none);
}

TEST(ExamplesWalked, AnExampleWalkedHasEveryGaitFeatureOffAndKeepsItsPathAndTurns) {
    const PatternFeatures s = PatternFeatures::gait12;
    const PatternCode forward = bit_of(s, "moving_forward"), turning = bit_of(s, "turning_left");
    const PatternCode flight = bit_of(s, "flight"), quick = bit_of(s, "quick_steps");
    const std::vector<PatternCode> run = {forward | flight | quick, forward | turning | quick, forward};
    EXPECT_EQ(walked_sequence(run, s), (std::vector<PatternCode>{forward, forward | turning, forward}));
    EXPECT_TRUE(walked_sequence(run, PatternFeatures::templates39).empty()) << "no gait feature to turn off";
    EXPECT_TRUE(walked_sequence({}, s).empty());
}

MotionTemplate template_of(PatternFeatures set, const std::vector<std::vector<std::uint8_t>>& columns) {
    MotionTemplate t;
    t.features = set;
    for (const auto& c : columns) {
        auto& q = t.quantized.emplace_back();
        q.fill(kGrayQuantized);
        for (std::size_t f = 0; f < c.size(); ++f) q[f] = c[f];
    }
    return t;
}

// The share of columns requiring travel on: gray or off does not count; a set without
// travel features, or no columns, is 0.
TEST(ExamplesWalked, TravellingShareCountsTheColumnsThatRequireTravel) {
    const std::uint8_t g = kGrayQuantized;
    // gait12's bit 4 is moving_forward, bit 5 moving_backward.
    const MotionTemplate t = template_of(PatternFeatures::gait12,
                                         {{0, 0, 0, 0, 1}, {0, 0, 0, 0, 0, 1}, {0, 0, 0, 0, g}, {0, 0, 0, 0, 0, 0}});
    EXPECT_FLOAT_EQ(travelling_share(t), 0.5f);
    EXPECT_FLOAT_EQ(travelling_share(template_of(PatternFeatures::templates39, {{1, 1, 1, 1, 1}})), 0.0f);
    EXPECT_FLOAT_EQ(travelling_share(template_of(PatternFeatures::gait12, {})), 0.0f);
}

ExamplesAloneCandidate candidate(PatternFeatures set, std::vector<float> left_out, std::vector<float> still,
                                 std::vector<float> at_rest, std::vector<float> walked = {}, float travelling = 0) {
    std::vector<float> mirror = left_out;  // its own mirror image
    return {set,  std::move(left_out), std::move(mirror), std::move(still), std::move(at_rest),
            1000, std::move(walked),   travelling};
}

// A run: the 39 tells it from holding still and is kept, but it has no gait feature, so a
// walk along the same path lies as near. In gait12 the examples travel in every column and
// their walked images lie at 0.025 (the template requires the flight and quick steps): the 12
// replaces the 39, its threshold the cut against the walked images and poses at rest (0.0175,
// halfway from 0.01 to 0.025), at most halfway to the nearest of them (0.0125).
TEST(ExamplesWalked, AGaitSetThatTellsTheExamplesFromThemselvesWalkedReplacesASetBlindToTheGait) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.02f, 0.03f}, {0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}),
        candidate(PatternFeatures::gait12, {0.0f, 0.008f, 0.01f}, {0.0f, 0.0f, 0.0f}, {0.14f, 0.14f, 0.15f},
                  {0.025f, 0.025f, 0.025f}, 0.99f)};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 1u) << r.why;
    EXPECT_TRUE(r.walked);
    EXPECT_FALSE(r.exact);
    EXPECT_NEAR(r.threshold, 0.0125f, 1e-6f);
    EXPECT_NE(r.why.find("the examples are a gait (travelling in 99 % of the template's columns) and the 12 tells "
                         "them from themselves walked (median 0.025 against 0.008 left out), the 39 does not"),
              std::string::npos)
        << r.why;
}

// Not a gait: a deposit's step travels in a quarter of the template's columns; the 39 stays.
TEST(ExamplesWalked, ExamplesThatTravelInLessThanHalfTheColumnsAreNotAGait) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.02f, 0.03f}, {0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}),
        candidate(PatternFeatures::gait12, {0.0f, 0.008f, 0.01f}, {0.0f, 0.0f, 0.0f}, {0.14f, 0.14f, 0.15f},
                  {0.05f, 0.05f, 0.05f}, 0.25f)};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 0u) << r.why;
    EXPECT_FALSE(r.walked);
}

// A gait whose template does not require how the feet move (its walked images lie within
// kMirrorApartAtLeast: a sneak's steps, a walk's) is not told from itself walked; nothing
// changes.
TEST(ExamplesWalked, AGaitTheTemplateDoesNotTellFromItselfWalkedChangesNothing) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.02f, 0.03f}, {0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}),
        candidate(PatternFeatures::gait12, {0.0f, 0.008f, 0.01f}, {0.0f, 0.0f, 0.0f}, {0.14f, 0.14f, 0.15f},
                  {0.01f, 0.015f, 0.02f}, 1.0f)};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 0u) << r.why;
}

// Of two gait sets, the one whose walked images lie farthest relative to its left-out
// examples; and the examples agreeing exactly still come last and win.
TEST(ExamplesWalked, OfTwoGaitSetsTheFartherWalkedWinsAndAgreeingExactlyComesLast) {
    std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.02f, 0.03f}, {0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}),
        candidate(PatternFeatures::gait11, {0.0f, 0.01f, 0.02f}, {0.0f, 0.0f, 0.0f}, {0.14f, 0.14f, 0.15f},
                  {0.03f, 0.03f, 0.03f}, 0.9f),
        candidate(PatternFeatures::gait12, {0.0f, 0.01f, 0.02f}, {0.0f, 0.0f, 0.0f}, {0.14f, 0.14f, 0.15f},
                  {0.06f, 0.06f, 0.06f}, 0.9f)};
    ExamplesAloneChoice r = choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 2u) << r.why;
    c[1].left_out = {0.0f, 0.001f, 0.002f};  // gait11's performers now agree exactly
    r = choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 1u) << r.why;
    EXPECT_TRUE(r.exact);
    EXPECT_FALSE(r.walked);
}

// A kick: the 39's left-out examples (0.05-0.12) lie as far as the examples held still, no
// set tells them apart, and the 39 stays; its threshold, which the range would put at 0.08,
// is below the nearest held-still pose (0.06): a pattern must not fire on its performer
// standing in its own pose.
TEST(ExamplesWalked, TheRulesSetsThresholdStaysBelowTheNearestHeldStillPose) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.05f, 0.07f, 0.12f}, {0.06f, 0.08f, 0.09f}, {0.08f, 0.08f, 0.09f})};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 0u);
    EXPECT_LT(r.threshold, 0.06f);
    EXPECT_GT(r.threshold, 0.0599f);
}

// Bandai Namco's run from examples alone, each style left out in turn: in the 39 the walks
// and turning walks lie within its threshold (F1 0.388 before); in gait12 the run is told
// from itself walked and most of the held-out styles' runs are found.
TEST(ExamplesWalked, TheGameRigsRunIsLearnedInGaitTwelveAndRejectsTheWalks) {
    KINEDEX_REQUIRE_DATA();
    const CliRun eval = run_kinedex("eval " + data_dir() + "/bandai2 --examples-only --no-beside --json --class run");
    ASSERT_EQ(eval.status, 0) << eval.err;
    const auto j = nlohmann::json::parse(eval.out);
    const auto& run = j["classes"]["run"];
    EXPECT_EQ(run["feature_sets"].get<std::string>(), "12 12 12 12 12 12 12");
    EXPECT_GE(run["f1"].get<double>(), 0.8);
}

}  // namespace
}  // namespace kinedex::test
