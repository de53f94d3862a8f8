// With negatives, several performers, the examples agreeing exactly
// (core/offline/exact_with_negatives.hpp): a set in which every performer left out is found
// at a distance near 0, whose template tells the examples from themselves at rest, and whose
// tight cut leaves every negative beyond it, replaces the set chosen on F1.
#include <gtest/gtest.h>

#include <limits>

#include "kinedex/core/offline/exact_with_negatives.hpp"

namespace kinedex::test {
namespace {

ExamplesAloneCandidate candidate(PatternFeatures set, std::vector<float> left_out, std::vector<float> at_rest,
                                 std::size_t specified) {
    std::vector<float> mirror = left_out;  // its own mirror image
    std::vector<float> still(left_out.size(), 0.0f);
    return {set, std::move(left_out), std::move(mirror), std::move(still), std::move(at_rest), specified};
}

// A walk: in the 39 the performers left out lie at 0.01-0.03, in gait12 at 0.002 or less and
// at rest at 0.08; every negative lies at 0.02 or more from the 12's template.
const std::vector<ExamplesAloneCandidate> kWalk = {
    candidate(PatternFeatures::templates39, {0.01f, 0.01f, 0.03f}, {0.1f, 0.1f, 0.1f}, 9000),
    candidate(PatternFeatures::gait12, {0.0f, 0.001f, 0.002f}, {0.08f, 0.08f, 0.09f}, 3000)};

TEST(ExactWithNegatives, ASetAgreeingExactlyWithEveryNegativeBeyondItsCutIsChosen) {
    const std::vector<std::vector<float>> neg = {{0.05f, 0.2f}, {0.02f, 0.3f}};
    const auto r = choose_exact_with_negatives(kWalk, neg, false);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->chosen, 1u);
    // Halfway above the largest left-out distance (choose_threshold with nothing above it:
    // 0.002 and 0.002 x 1.25 + 0.005), below the poses at rest.
    EXPECT_NEAR(r->threshold, 0.5f * (0.002f + 0.002f * 1.25f + 0.005f), 1e-6f);
    EXPECT_NE(r->why.find("agrees exactly in the 12"), std::string::npos) << r->why;
    EXPECT_NE(r->why.find("nearest negative 0.020"), std::string::npos) << r->why;
}

// One negative within the cut (a walk-turn's straight steps are a walk in gait12): the
// exact agreement is not the motion's alone, and the choice stands.
TEST(ExactWithNegatives, ANegativeWithinTheCutKeepsTheChoice) {
    const std::vector<std::vector<float>> neg = {{0.05f, 0.2f}, {0.02f, 0.001f}};
    EXPECT_FALSE(choose_exact_with_negatives(kWalk, neg, false));
}

// A negative the template cannot reach is beyond any cut.
TEST(ExactWithNegatives, AnUnreachedNegativeIsBeyondTheCut) {
    const float never = std::numeric_limits<float>::infinity();
    const std::vector<std::vector<float>> neg = {{0.05f}, {never, 0.1f}};
    const auto r = choose_exact_with_negatives(kWalk, neg, false);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->chosen, 1u);
}

// Agreeing exactly is not enough: a template that does not tell the examples from rest (they
// lie as near at rest as left out) is not taken, whatever the negatives.
TEST(ExactWithNegatives, ASetThatDoesNotTellTheExamplesFromRestIsNotTaken) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::gestures20, {0.0f, 0.001f, 0.002f}, {0.001f, 0.002f, 0.002f}, 3000)};
    const std::vector<std::vector<float>> neg = {{0.2f}};
    EXPECT_FALSE(choose_exact_with_negatives(c, neg, false));
}

// A left-out example beyond kExactMatchDistance: the examples do not agree exactly.
TEST(ExactWithNegatives, ALeftOutExampleBeyondTheExactDistanceIsNotExact) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::gait12, {0.0f, 0.001f, 2 * kExactMatchDistance}, {0.08f, 0.08f, 0.09f}, 3000)};
    const std::vector<std::vector<float>> neg = {{0.2f}};
    EXPECT_FALSE(choose_exact_with_negatives(c, neg, false));
}

// Of two sets that qualify, the template specifying the more entries.
TEST(ExactWithNegatives, OfSeveralTheTemplateSpecifyingTheMostEntries) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::gait11, {0.0f, 0.001f, 0.002f}, {0.09f, 0.09f, 0.09f}, 2500),
        candidate(PatternFeatures::gait12, {0.0f, 0.001f, 0.002f}, {0.08f, 0.08f, 0.09f}, 3000),
        candidate(PatternFeatures::gestures20, {0.0f, 0.001f, 0.002f}, {0.08f, 0.08f, 0.09f}, 2800)};
    const std::vector<std::vector<float>> neg = {{0.2f}, {0.2f}, {0.2f}};
    const auto r = choose_exact_with_negatives(c, neg, false);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->chosen, 1u);
}

}  // namespace
}  // namespace kinedex::test
