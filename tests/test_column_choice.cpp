// The columns a template specifies (core/offline/column_choice.hpp): the per-feature
// decomposition of a match against the matcher's own distance, and the greedy choice on
// hand-made evidence whose answer is known.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "kinedex/core/offline/column_choice.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/runtime/mt_matcher.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

// A random template in the 31 (some entries gray) and random columns near its pattern.
MotionTemplate random_template(std::mt19937& rng, int rows, int warp) {
    MotionTemplate t;
    t.features = PatternFeatures::relational31;
    t.max_warp = warp;
    std::uniform_real_distribution<float> u(0, 1);
    for (int i = 0; i < rows; ++i) {
        std::array<float, kMaxPatternFeatures> c{};
        for (int f = 0; f < 31; ++f) {
            const float r = u(rng);
            c[f] = r < 0.4f ? 0.0f : r < 0.8f ? 1.0f : 0.5f;
        }
        t.mt.push_back(c);
    }
    quantize(t, 0.05f);
    return t;
}

std::vector<PatternCode> random_columns(std::mt19937& rng, int n) {
    std::vector<PatternCode> out;
    std::uniform_int_distribution<std::uint32_t> bits(0, (1u << 31) - 1);
    for (int j = 0; j < n; ++j) out.push_back(bits(rng));
    return out;
}

TEST(ColumnChoice, MatchDistanceIsTheMatchersAndItsMismatchesSumToIt) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 60; ++trial) {
        const int warp = 2 + trial % 3;
        const MotionTemplate t = random_template(rng, 3 + trial % 9, warp);
        const std::vector<PatternCode> columns = random_columns(rng, 5 + trial % 23);
        const FeatureMismatches m = mismatches_along_match(t, columns);
        const float expected = min_distance(t, columns);
        if (std::isinf(expected)) {
            EXPECT_TRUE(std::isinf(m.distance)) << trial;
            continue;
        }
        EXPECT_NEAR(m.distance, expected, 1e-5) << trial;
        float sum = 0, entries = 0;
        for (int f = 0; f < kMaxPatternFeatures; ++f) sum += m.mismatches[f], entries += m.entries[f];
        EXPECT_NEAR(sum * mismatch_cost(t), m.distance, 1e-5) << trial;
        EXPECT_NEAR(entries, 1.0f / mismatch_cost(t), 1e-3) << trial;
        // Every feature's distance is the subset of all of them.
        EXPECT_NEAR(subset_distance(m, (PatternCode{1} << 31) - 1), m.distance, 1e-5) << trial;
    }
}

TEST(ColumnChoice, ClipShorterThanTheWarpAllowsHasNoMatch) {
    std::mt19937 rng(3);
    const MotionTemplate t = random_template(rng, 12, 2);
    const FeatureMismatches m = mismatches_along_match(t, random_columns(rng, 2));
    EXPECT_TRUE(std::isinf(m.distance));
    EXPECT_TRUE(std::isinf(subset_distance(m, 1)));
}

// Evidence by hand: each clip's mismatches and entries per feature.
FeatureMismatches evidence(std::initializer_list<float> mismatches, float entries_each = 10) {
    FeatureMismatches m;
    int f = 0;
    for (float x : mismatches) m.mismatches[f] = x, m.entries[f] = entries_each, ++f;
    m.distance = 0;
    return m;
}

TEST(ColumnChoice, KeepsTheFeaturesThatSeparateAndDropsThoseThatOnlyVary) {
    // Feature 0 tells every negative apart and the examples agree on it; feature 1 the
    // examples disagree on as much as the negatives; feature 2 tells only the second
    // negative apart; feature 3 the examples and the negatives agree on.
    ColumnEvidence e;
    e.features = PatternFeatures::relational31;
    e.examples = {evidence({0, 4, 0, 0}), evidence({0, 5, 0, 0}), evidence({1, 3, 0, 0})};
    e.negatives = {evidence({8, 4, 0, 0}), evidence({3, 5, 9, 0}), evidence({7, 4, 6, 0})};
    const PatternCode chosen = choose_columns(e);
    EXPECT_TRUE(chosen & 1) << chosen;
    EXPECT_FALSE(chosen & 2) << chosen;
    EXPECT_TRUE(chosen & 4) << chosen;
}

TEST(ColumnChoice, NothingSpecifiedChoosesNothing) {
    ColumnEvidence e;
    e.examples = {evidence({0, 0}, 0)};
    e.negatives = {evidence({0, 0}, 0)};
    EXPECT_EQ(choose_columns(e), 0u);
}

TEST(ColumnChoice, SubsetTemplateSpecifiesOnlyTheSubset) {
    std::vector<TemplateColumn> columns(6, TemplateColumn{});
    for (std::size_t i = 0; i < columns.size(); ++i) columns[i][0] = static_cast<float>(i % 2), columns[i][1] = 1;
    const MotionTemplate t = subset_template(columns, PatternFeatures::relational31, 0x1, 0.05f, 2);
    ASSERT_FALSE(t.quantized.empty());
    for (const auto& row : t.quantized) {
        EXPECT_NE(row[0], 2);
        for (int f = 1; f < 31; ++f) EXPECT_EQ(row[f], 2) << f;
    }
}

// Three performers' examples and negatives in the 31, in features that are their own mirror
// images (so the mirror images are the clips themselves): kSeparates on for twelve columns in
// the examples and never in the negatives; kBroken on through most of every clip but off for
// four columns in the middle of the third performer's (the others' template requires it
// there; it separates nothing); kAgreed on throughout in every clip.
constexpr int kSeparates = 10, kBroken = 21, kAgreed = 22;

std::vector<PatternCode> clip(int performer, int take, bool example) {
    std::vector<PatternCode> out(40, PatternCode{1} << kAgreed);
    const int on = 10 + take, off = on + 12;
    for (int j = 0; j < 40; ++j) {
        if (example && j >= on && j < off) out[j] |= PatternCode{1} << kSeparates;
        if (j >= 4 && j < 34 && !(performer == 2 && j >= 14 && j < 18)) out[j] |= PatternCode{1} << kBroken;
    }
    return out;
}

TEST(ColumnChoice, LearnDropsAFeatureThatSeparatesNothingAndAPerformerLeftOutBreaks) {
    std::vector<ClipColumns> columns;
    std::vector<std::pair<std::string, bool>> who;
    const std::string performers[] = {"p0", "p1", "p2"};
    for (int p = 0; p < 3; ++p)
        for (int t = 0; t < 2; ++t)
            for (bool example : {true, false}) {
                columns.push_back(ClipColumns{clip(p, t, example)});
                who.emplace_back(performers[p], example);
            }
    LearnChoice choice;
    const Pattern pattern = learn_marked("f0", columns, who, choice);
    ASSERT_NE(choice.chosen.columns, 0u) << choice.why;
    EXPECT_TRUE(choice.chosen.columns >> kSeparates & 1) << choice.why;
    EXPECT_FALSE(choice.chosen.columns >> kBroken & 1) << choice.why;
    EXPECT_EQ(choice.chosen.name(), fmt::format("31c{}", std::popcount(choice.chosen.columns)));
    EXPECT_NE(choice.why.find("columns: "), std::string::npos) << choice.why;
    const MotionTemplate& t = *pattern.motion_template();
    for (const auto& row : t.quantized) EXPECT_EQ(row[kBroken], 2) << "the broken feature gray";
    // The pattern still tells the examples from the negatives.
    for (std::size_t i = 0; i < columns.size(); ++i)
        EXPECT_EQ(min_distance(t, columns[i][0]) <= t.threshold, who[i].second) << i;
}

}  // namespace
}  // namespace kinedex::test
