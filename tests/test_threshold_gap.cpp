// The gap around a template's threshold (core/offline/threshold_gap.hpp) and the choice it
// settles in learn: with three performers or more and negatives of theirs, of two sets that
// get equally few clips wrong the one with the wider gap wins; with two performers a tie
// keeps the earlier set, as before.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/threshold_gap.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(ThresholdGap, NearestNegativeBeyondLessFarthestExampleWithin) {
    const std::vector<float> examples = {0.001f, 0.004f, 0.02f};   // 0.02 is missed: not within
    const std::vector<float> negatives = {0.003f, 0.009f, 0.05f};  // 0.003 is let in: not beyond
    EXPECT_FLOAT_EQ(threshold_gap(examples, negatives, 0.006f), 0.009f - 0.004f);
}

TEST(ThresholdGap, NoExampleWithinCountsAsZeroAndNoNegativeBeyondAsInfinity) {
    const std::vector<float> far = {0.5f}, near = {0.01f};
    EXPECT_FLOAT_EQ(threshold_gap(far, std::vector<float>{0.2f}, 0.1f), 0.2f);
    EXPECT_EQ(threshold_gap(near, far, 0.6f), kInf);
    EXPECT_EQ(threshold_gap(near, std::vector<float>{kInf}, 0.02f), kInf);
}

TEST(ThresholdGap, FewerWrongFirstThenTheWiderGapAndATieKeepsTheEarlier) {
    EXPECT_TRUE(widest_gap_first(0, 0.001f, 1, 0.5f));
    EXPECT_FALSE(widest_gap_first(1, 0.5f, 0, 0.001f));
    EXPECT_TRUE(widest_gap_first(2, 0.03f, 2, 0.02f));
    EXPECT_FALSE(widest_gap_first(2, 0.02f, 2, 0.03f));
    EXPECT_FALSE(widest_gap_first(2, 0.02f, 2, 0.02f));
    EXPECT_FALSE(widest_gap_first(0, kInf, 0, kInf));
}

// The cut by fewest wrong, then the gap: where the F1-best cut lets seven negatives in to
// find six examples more, the cut with six wrong (the six examples missed) is taken,
// halfway to the next distance; choose_threshold keeps the F1-best (0.774 against 0.667).
TEST(ThresholdGap, TheCutGetsTheFewestClipsWrongWhereTheF1BestLetsMoreIn) {
    std::vector<float> examples(6, 0.001f), negatives(7, 0.03f);
    examples.insert(examples.end(), 6, 0.05f);
    negatives.push_back(0.2f);
    EXPECT_FLOAT_EQ(widest_gap_threshold(examples, negatives), 0.5f * (0.001f + 0.03f) * (1 + kHalfwayRounding));
    EXPECT_FLOAT_EQ(choose_threshold(examples, negatives), 0.5f * (0.05f + 0.2f));
}

// Of two cuts with one clip wrong each, the wider gap: below 0.030 (0.025 - 0.002 wide)
// rather than above it (0.031 - 0.030), where the F1-best cut, one example more, lies.
TEST(ThresholdGap, OfCutsEquallyWrongTheWiderGapWinsAndTheF1BestMayNot) {
    const std::vector<float> examples = {0.001f, 0.002f, 0.030f}, negatives = {0.025f, 0.031f};
    EXPECT_FLOAT_EQ(widest_gap_threshold(examples, negatives), 0.5f * (0.002f + 0.025f) * (1 + kHalfwayRounding));
    EXPECT_FLOAT_EQ(choose_threshold(examples, negatives), 0.5f * (0.030f + 0.031f));
}

// Three entries of 196 lie exactly halfway between no entry and six: a clip there is
// within, though 6/196 summed in float may round below twice 3/196.
TEST(ThresholdGap, AClipExactlyHalfwayIsWithin) {
    const float six = std::nextafter(6.0f / 196, 0.0f), three = std::nextafter(3.0f / 196, 1.0f);
    const std::vector<float> examples = {0.0f, 0.0f}, negatives = {six};
    EXPECT_LE(three, widest_gap_threshold(examples, negatives));
    EXPECT_LT(widest_gap_threshold(examples, negatives), six);
}

TEST(ThresholdGap, TheCutAboveTheLastDistanceAndWithoutFiniteOnes) {
    const std::vector<float> none;
    EXPECT_FLOAT_EQ(widest_gap_threshold(std::vector<float>{0.01f, 0.02f}, none),
                    0.5f * (0.02f + 0.02f * 1.25f + 0.005f) * (1 + kHalfwayRounding));
    EXPECT_FLOAT_EQ(widest_gap_threshold(std::vector<float>{0.01f, kInf}, std::vector<float>{0.5f}),
                    0.5f * (0.01f + 0.5f) * (1 + kHalfwayRounding));
    EXPECT_FLOAT_EQ(widest_gap_threshold(std::vector<float>{kInf}, none), 0.1f);
    EXPECT_FLOAT_EQ(widest_gap_threshold(none, none), 0.1f);
}

// The raise for rounding stops short of the next distance: a negative nearer the cut than
// the rounding (its distance to another template's entries) stays beyond.
TEST(ThresholdGap, TheRaiseNeverReachesTheNextDistance) {
    const std::vector<float> examples{0.2f, 0.3f, 499.0f / 999.0f}, negatives{500.0f / 1001.0f, 0.9f};
    const float tau = widest_gap_threshold(examples, negatives);
    EXPECT_GE(tau, 499.0f / 999.0f);
    EXPECT_LT(tau, 500.0f / 1001.0f);
}

// Forty columns per clip in two sets, in features that are their own mirror images (so the
// mirror images are the clips themselves and never negatives). In both sets a window
// feature shapes the motion alike in examples and negatives. In the 31 the negatives lack
// one feature every example has on throughout (near: 1 entry of 31 per column); in the 39
// they lack three (far: 3 of 39). Both sets tell every example from every negative.
constexpr int kWindow31 = 21, kAgreed31 = 22;
constexpr int kWindow39 = 22, kAgreed39[] = {8, 9, 23};

ClipColumns two_set_clip(int take, bool example) {
    std::vector<PatternCode> in31(40), in39(40);
    for (int j = 0; j < 40; ++j) {
        const bool window = j >= 10 + take && j < 22 + take;
        if (window) in31[j] |= PatternCode{1} << kWindow31, in39[j] |= PatternCode{1} << kWindow39;
        if (!example) continue;
        in31[j] |= PatternCode{1} << kAgreed31;
        for (const int f : kAgreed39) in39[j] |= PatternCode{1} << f;
    }
    ClipColumns c(static_cast<std::size_t>(PatternFeatures::templates39) + 1);
    c[static_cast<std::size_t>(PatternFeatures::relational31)] = in31;
    c[static_cast<std::size_t>(PatternFeatures::templates39)] = in39;
    return c;
}

LearnChoice choice_with_performers(int performers) {
    std::vector<ClipColumns> columns;
    std::vector<std::pair<std::string, bool>> who;
    for (int p = 0; p < performers; ++p)
        for (int take = 0; take < 2; ++take)
            for (const bool example : {true, false}) {
                columns.push_back(two_set_clip(take, example));
                who.emplace_back("p" + std::to_string(p), example);
            }
    LearnChoice choice;
    const Pattern pattern = learn_marked("gap", columns, who, choice);
    // Whichever set, the pattern tells every example from every negative.
    const MotionTemplate& t = *pattern.motion_template();
    for (std::size_t i = 0; i < columns.size(); ++i) {
        const std::span<const PatternCode> c = columns_in(columns[i], t.features);
        EXPECT_EQ(min_distance(t, std::vector<PatternCode>(c.begin(), c.end())) <= t.threshold, who[i].second)
            << i << ": " << choice.why;
    }
    return choice;
}

TEST(ThresholdGap, ThreePerformersTakeTheSetWhoseNegativesLieFarther) {
    const LearnChoice choice = choice_with_performers(3);
    EXPECT_EQ(choice.chosen.features, PatternFeatures::templates39) << choice.why;
    EXPECT_TRUE(choice.held_out.has_value());
    EXPECT_NE(choice.why.find("around the threshold (fewest wrong, then the widest gap)"), std::string::npos)
        << choice.why;
}

TEST(ThresholdGap, TwoPerformersKeepTheEarlierSetOnATie) {
    const LearnChoice choice = choice_with_performers(2);
    EXPECT_EQ(choice.chosen.features, PatternFeatures::relational31) << choice.why;
    EXPECT_FALSE(choice.held_out.has_value());
    EXPECT_EQ(choice.why.find("widest gap"), std::string::npos) << choice.why;
}

}  // namespace
}  // namespace kinedex::test
