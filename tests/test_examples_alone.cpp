// Examples alone, several performers (core/offline/examples_alone_choice.hpp): the set
// whose template tells the examples from themselves held still, and thresholds below
// what is made from the examples (held-still poses, mirror images).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "kinedex/core/offline/examples_alone_choice.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

TEST(ExamplesAlone, HeldStillPosesRepeatTheFirstMiddleAndLastColumnForTheExamplesLength) {
    const std::vector<PatternCode> e = {1, 2, 3, 4, 5};
    const auto held = held_still_poses(e);
    ASSERT_EQ(held.size(), 3u);
    EXPECT_EQ(held[0], std::vector<PatternCode>(5, 1));
    EXPECT_EQ(held[1], std::vector<PatternCode>(5, 3));
    EXPECT_EQ(held[2], std::vector<PatternCode>(5, 5));
    EXPECT_TRUE(held_still_poses({}).empty());
}

ExamplesAloneCandidate candidate(PatternFeatures set, std::vector<float> left_out, std::vector<float> still,
                                 std::vector<float> mirror = {}) {
    if (mirror.empty()) mirror = left_out;  // as near as the examples: its own mirror image
    return {set, std::move(left_out), std::move(mirror), std::move(still), {}, 0, {},
            0};  // at rest, walked not measured
}

// The rule's set tells the examples from holding still: it is kept, with the rule's
// threshold (halfway above 0.02 is below 0.04: the floor), the held-still poses far above.
TEST(ExamplesAlone, TheRulesSetIsKeptWhenItTellsTheExamplesFromHoldingStill) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.01f, 0.02f}, {0.2f, 0.2f, 0.2f}),
        candidate(PatternFeatures::gestures20, {0.001f, 0.001f, 0.001f}, {0.3f, 0.3f, 0.3f})};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 0u);
    EXPECT_FLOAT_EQ(r.threshold, kExamplesOnlyThresholds.lo);
    EXPECT_TRUE(r.why.empty()) << r.why;
}

// The 39 tells the examples from holding still, narrowly (held still 0.05 against 0.01 left
// out: a ratio of 3.7 with kExactMatchDistance added); the 20 does so 4 times as clearly or
// more (0.1 against 0.001: 17.5) and replaces it, its threshold the range's floor (0.04,
// below halfway to the nearest held-still pose). At 3 times as clearly the 39 stays.
TEST(ExamplesAlone, ASetThatTellsTheExamplesFromHoldingStillFourTimesAsClearlyReplacesTheRulesSet) {
    const auto with = [](float still_20) {
        const std::vector<ExamplesAloneCandidate> c = {
            candidate(PatternFeatures::templates39, {0.01f, 0.01f, 0.02f}, {0.05f, 0.05f, 0.05f}),
            candidate(PatternFeatures::gestures20, {0.001f, 0.001f, 0.001f}, {still_20, still_20, still_20})};
        return choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    };
    const ExamplesAloneChoice r = with(0.1f);
    EXPECT_EQ(r.chosen, 1u) << r.why;
    EXPECT_FLOAT_EQ(r.threshold, kExamplesOnlyThresholds.lo);
    EXPECT_NE(r.why.find("the 20 tells the examples from themselves held still 4.8 times as clearly as the 39"),
              std::string::npos)
        << r.why;
    // 3 x 3.67 = 11: held still at 0.061 gives the 20 a ratio of 11 (0.066 / 0.006).
    EXPECT_EQ(with(0.061f).chosen, 0u);
}

// The 39's template lies as near the examples held still as the examples left out: it
// does not see the motion. The 20 does (0.06 against 0.01), and its threshold is at most
// halfway to the nearest held-still pose (0.06 / 2), below the rule's floor of 0.04.
TEST(ExamplesAlone, ASetThatDoesNotTellTheExamplesFromHoldingStillIsReplaced) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.02f, 0.02f, 0.03f}, {0.01f, 0.01f, 0.01f}),
        candidate(PatternFeatures::directional51, {0.02f, 0.02f, 0.02f}, {0.05f, 0.05f, 0.05f}),
        candidate(PatternFeatures::gestures20, {0.01f, 0.01f, 0.01f}, {0.06f, 0.08f, 0.09f})};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::directional51, false);
    EXPECT_EQ(r.chosen, 2u) << "the 20's held-still poses lie farthest relative to its left-out examples";
    EXPECT_NEAR(r.threshold, 0.03f, 1e-6f);
    EXPECT_NE(r.why.find("the 39 does not tell the examples from themselves held still"), std::string::npos) << r.why;
    EXPECT_NE(r.why.find("the 20 does best"), std::string::npos) << r.why;
}

// A left-out example the template cannot reach (inf: slower than its warp allows) does not
// count in the test: the 20 reaches two of three at 0.01-0.03 and its held-still poses lie
// at 0.07 or more; counted, the unreached ones would make its median infinite.
TEST(ExamplesAlone, LeftOutExamplesTheTemplateCannotReachDoNotCountInTheHeldStillTest) {
    const float inf = std::numeric_limits<float>::infinity();
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.02f, 0.02f, 0.03f, 0.03f}, {0.01f, 0.01f, 0.01f, 0.01f}),
        candidate(PatternFeatures::gestures20, {0.01f, 0.03f, inf, inf}, {0.07f, 0.08f, 0.09f, 0.09f})};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 1u) << r.why;
}

TEST(ExamplesAlone, WhenNoSetTellsTheExamplesFromHoldingStillTheRulesSetStays) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.02f, 0.02f}, {0.01f, 0.01f}),
        candidate(PatternFeatures::gestures20, {0.02f, 0.02f}, {0.03f, 0.03f})};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::templates39, false);
    EXPECT_EQ(r.chosen, 0u);
    EXPECT_NE(r.why.find("no set tells"), std::string::npos) << r.why;
}

// Not its own mirror image: the 39 sees the motion but lets its mirror images in (they lie
// among the examples); the widest rejects them and replaces it, its threshold below them.
TEST(ExamplesAlone, TheSetThatTellsTheMirrorImagesApartReplacesTheRulesSet) {
    const std::vector<ExamplesAloneCandidate> c = {
        candidate(PatternFeatures::templates39, {0.01f, 0.01f, 0.02f}, {0.2f, 0.2f, 0.2f}, {0.01f, 0.015f, 0.02f}),
        candidate(PatternFeatures::directional51, {0.01f, 0.01f, 0.02f}, {0.2f, 0.2f, 0.2f}, {0.05f, 0.06f, 0.07f})};
    const ExamplesAloneChoice r =
        choose_examples_alone(c, PatternFeatures::templates39, PatternFeatures::directional51, true);
    EXPECT_EQ(r.chosen, 1u);
    EXPECT_LT(r.threshold, 0.05f);
    EXPECT_GE(r.threshold, 0.02f);
    EXPECT_NE(r.why.find("the 51 tells them from their mirror images better"), std::string::npos) << r.why;
}

// Through the job: three performers' examples whose 39 columns never change (the motion is
// invisible there: it is its own pose held) but whose 20 columns do. Learn picks the 20,
// and its pattern does not fire on an example held still.
TEST(ExamplesAlone, TheJobLearnsInTheSetThatSeesTheMotion) {
    const auto i39 = static_cast<std::size_t>(PatternFeatures::templates39);
    const auto i20 = static_cast<std::size_t>(PatternFeatures::gestures20);
    std::vector<ClipColumns> columns;
    std::vector<std::string> who;
    for (int performer = 0; performer < 3; ++performer)
        for (int take = 0; take < 2; ++take) {
            ClipColumns c(std::max(i39, i20) + 1);
            const int rise = 10 + performer + take;  // columns before the hands go up
            for (int k = 0; k < 40; ++k) {
                c[i39].push_back(0b101);
                // The hands go up through five levels, one bit each, then down again.
                const int phase = k - rise;
                c[i20].push_back(phase < 0 || phase >= 20 ? PatternCode{1} : PatternCode{1} << (1 + phase / 4));
            }
            columns.push_back(std::move(c));
            who.emplace_back(1, static_cast<char>('a' + performer));
        }
    std::vector<LearnClip> examples;
    for (std::size_t i = 0; i < columns.size(); ++i) examples.push_back({&columns[i], who[i]});
    Pattern p;
    LearnChoice choice;
    LearnTemplateJob job;
    job.name = "raise";
    job.examples = examples;
    job.pattern = &p;
    job.choice = &choice;
    job.Run();
    EXPECT_EQ(choice.chosen.features, PatternFeatures::gestures20) << choice.why;
    EXPECT_NE(choice.why.find("does not tell the examples from themselves held still"), std::string::npos)
        << choice.why;
    const MotionTemplate& t = *p.motion_template();
    for (const auto& still : held_still_poses(columns[0][i20])) EXPECT_GT(min_distance(t, still), t.threshold);
    EXPECT_LE(min_distance(t, columns[0][i20]), t.threshold);
}

// Bandai Namco's raises and waves of one hand, from examples alone, each style left out in
// turn: the 39 does not tell them from the examples held still, the 20 does and it (or
// gestures22, the 20 and the forearm swings) is chosen in every fold, and the pattern rejects the mirror image (the
// other hand's clips: no left/right hit). Before, the 39 or the 51 at thresholds of 0.04-0.08 found nearly every clip
// (docs/design.md, "Examples alone, several performers: the examples held still").
TEST(ExamplesAlone, OneHandsRaiseAndWaveOfTheGameRigAreLearnedInTheTwenty) {
    KINEDEX_REQUIRE_DATA();
    const CliRun eval = run_kinedex("eval " + data_dir() +
                                    "/bandai2 --examples-only --no-beside --json --class raise-up-right-hand "
                                    "--class wave-left-hand");
    ASSERT_EQ(eval.status, 0) << eval.err;
    const auto j = nlohmann::json::parse(eval.out);
    ASSERT_EQ(j["classes"].size(), 2u);
    for (const auto& [name, c] : j["classes"].items()) {
        // The 20, or gestures22 (the 20 and the forearm swings, which tell a wave in any style).
        std::istringstream sets(c["feature_sets"].get<std::string>());
        int folds = 0;
        for (std::string set; sets >> set; ++folds) EXPECT_TRUE(set == "20" || set == "22") << name << ": " << set;
        EXPECT_EQ(folds, 7) << name;
        EXPECT_GE(c["f1"].get<double>(), 0.8) << name;
        EXPECT_GE(c["precision"].get<double>(), 0.85) << name;
    }
    EXPECT_EQ(j["left_right_hits"].get<int>(), 0);
    EXPECT_GT(j["left_right_clips"].get<int>(), 0);
}

}  // namespace
}  // namespace kinedex::test
