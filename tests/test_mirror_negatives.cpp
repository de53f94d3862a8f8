// The examples' mirror images as negatives (pattern_choice.hpp, differs_from_mirror_image):
// a pattern of a motion that is not its own mirror image rejects the mirror image without
// being shown it, from examples alone too; a motion that is its own mirror image is learned
// as before.
#include <gtest/gtest.h>

#include <algorithm>

#include "kinedex/core/offline/examples_alone_choice.hpp"
#include "kinedex/core/offline/mirror.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/direction_features.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

constexpr int kTurningLeft = kTemplateFeatureCount + 0, kTurnedLeft = kTemplateFeatureCount + 2,
              kMovingForward = kTemplateFeatureCount + 4;
constexpr PatternCode bit(int f) {
    return PatternCode{1} << f;
}
constexpr PatternCode k39 = bit(kTemplateFeatureCount) - 1;

// A hand-made walk of `n` columns in the 51: feature 9 of the 39 (its own mirror image) and
// moving forward throughout; a left turn sets turning left over columns [a, a + 14) and
// turned left over [a + 8, a + 22).
std::vector<PatternCode> walk(int n, int a, bool turning) {
    std::vector<PatternCode> c(static_cast<std::size_t>(n), bit(8) | bit(kMovingForward));
    if (turning)
        for (int i = 0; i < n; ++i) {
            if (i >= a && i < a + 14) c[static_cast<std::size_t>(i)] |= bit(kTurningLeft);
            if (i >= a + 8 && i < a + 22) c[static_cast<std::size_t>(i)] |= bit(kTurnedLeft);
        }
    return c;
}

// Performer p's name: "a", "b", ...
std::string performer_name(int p) {
    return std::string(1, static_cast<char>('a' + p));
}

std::vector<PatternCode> mirrored(std::vector<PatternCode> c) {
    for (PatternCode& x : c) x = mirror_code(PatternFeatures::directional51, x);
    return c;
}

// The clip's columns in the 39 (the 51's first 39 bits) and the 51; none in the 31.
ClipColumns columns(const std::vector<PatternCode>& c51) {
    ClipColumns out(3);
    out[2] = c51;
    for (PatternCode x : c51) out[1].push_back(x & k39);
    return out;
}

// Hand-made clips and who performed them; learn_clips() once every clip is added.
struct Clips {
    std::vector<ClipColumns> columns;
    std::vector<std::string> names;
    std::vector<LearnClip> clips;
    void add(const std::vector<PatternCode>& c51, const std::string& performer) {
        columns.push_back(kinedex::test::columns(c51));
        names.push_back(performer);
    }
    std::span<const LearnClip> learn_clips() {
        clips.clear();
        for (std::size_t i = 0; i < columns.size(); ++i) clips.push_back({&columns[i], names[i]});
        return clips;
    }
};

// Three performers' left turns, three takes each, varying in length and onset.
Clips left_turns(int performers = 3) {
    Clips out;
    for (int p = 0; p < performers; ++p)
        for (int take = 0; take < 3; ++take)
            out.add(walk(38 + 2 * p + take, 10 + p + take % 2, true), performer_name(p));
    return out;
}

Pattern learn(std::span<const LearnClip> ex, std::span<const LearnClip> neg, LearnChoice& choice) {
    Pattern p;
    LearnTemplateJob job;
    job.name = "turn-left";
    job.examples = ex;
    job.negatives = neg;
    job.pattern = &p;
    job.choice = &choice;
    EXPECT_TRUE(job.Validate());
    job.Run();
    return p;
}

float distance(const Pattern& p, const std::vector<PatternCode>& c51) {
    const MotionTemplate& t = tmpl(p);
    return min_distance(t, t.features == PatternFeatures::directional51 ? c51 : columns(c51)[1]);
}

TEST(MirrorNegatives, MedianAndTheRule) {
    EXPECT_EQ(median({3, 1, 2}), 2);
    EXPECT_EQ(median({4, 1, 2, 3}), 2.5f);
    EXPECT_TRUE(differs_from_mirror_image({0.05f, 0.06f, 0.07f}, {0.01f, 0.02f, 0.03f}));
    EXPECT_FALSE(differs_from_mirror_image({0.03f, 0.04f, 0.05f}, {0.01f, 0.02f, 0.03f})) << "twice is the margin";
    EXPECT_FALSE(differs_from_mirror_image({0, 0, 0}, {0, 0, 0})) << "a symmetric motion learned exactly";
    EXPECT_FALSE(differs_from_mirror_image({0.015f, 0.019f}, {0.001f, 0.002f})) << "a hair apart: the same motion";
    EXPECT_TRUE(differs_from_mirror_image({0.021f, 0.03f}, {0.001f, 0.002f}));
    EXPECT_FALSE(differs_from_mirror_image({}, {0.01f}));
}

// From examples alone, a left turn's pattern rejects a right turn it was never shown, and
// is learned in the 51 (the 39 cannot tell the two apart); a fresh left turn is found.
TEST(MirrorNegatives, ALeftTurnLearnedFromExamplesAloneRejectsARightTurn) {
    Clips ex = left_turns();
    LearnChoice choice;
    const Pattern p = learn(ex.learn_clips(), {}, choice);
    EXPECT_TRUE(choice.mirror_negatives) << choice.why;
    EXPECT_NE(choice.why.find("mirror images as negatives"), std::string::npos) << choice.why;
    EXPECT_EQ(choice.chosen.features, PatternFeatures::directional51) << choice.why;
    const std::vector<PatternCode> left = walk(41, 12, true), right = mirrored(left);
    EXPECT_LE(distance(p, left), tmpl(p).threshold);
    EXPECT_GT(distance(p, right), tmpl(p).threshold);
    // Without the mirror images the rule's threshold (at least 0.04) would take the right turn.
    EXPECT_LT(distance(p, right), kExamplesOnlyThresholds.lo);
}

// With negatives that are not turns (straight walks), the same: the right turn is rejected.
TEST(MirrorNegatives, WithOtherNegativesTheMirrorImagesJoinThem) {
    Clips ex = left_turns(), neg;
    for (int p = 0; p < 3; ++p) neg.add(walk(40 + p, 0, false), performer_name(p));
    LearnChoice choice;
    const Pattern p = learn(ex.learn_clips(), neg.learn_clips(), choice);
    // With negatives the template warps up to 3x (max_warp 3), and then the left-out turns
    // and their mirror images may lie too close for the rule to take the images; the 51
    // and the negatives still reject the right turn.
    EXPECT_EQ(choice.chosen.features, PatternFeatures::directional51) << choice.why;
    const std::vector<PatternCode> left = walk(41, 12, true);
    EXPECT_LE(distance(p, left), tmpl(p).threshold);
    EXPECT_GT(distance(p, mirrored(left)), tmpl(p).threshold);
}

// One performer (the live page's recordings): the threshold stays below the mirror images.
TEST(MirrorNegatives, OnePerformersLeftTurnRejectsARightTurn) {
    Clips ex = left_turns(1);
    LearnChoice choice;
    Pattern p;
    LearnTemplateJob job;
    job.name = "turn-left";
    job.examples = ex.learn_clips();
    job.options.features = PatternFeatures::directional51;
    job.pattern = &p;
    job.choice = &choice;
    job.Run();
    EXPECT_EQ(choice.performers, 1u);
    EXPECT_TRUE(choice.mirror_negatives) << choice.why;
    const std::vector<PatternCode> left = walk(39, 11, true);
    EXPECT_LE(distance(p, left), tmpl(p).threshold);
    EXPECT_GT(distance(p, mirrored(left)), tmpl(p).threshold);
    EXPECT_LT(distance(p, mirrored(left)), kExamplesOnlyThresholds.lo);
}

// A motion that is its own mirror image (here a straight walk with a pair of left/right
// features on together) gets no mirror negatives: its set and threshold are the rule's for
// examples alone without them (examples_alone_choice.hpp). Every performer of this hand-made
// walk agrees exactly, and at rest (moving forward off) it lies far in the 51: the 51, its
// threshold halfway above the largest left-out distance, at most the cut against the poses at
// rest and halfway to the nearest of them, none of it against the mirror images.
TEST(MirrorNegatives, AMotionThatIsItsOwnMirrorImageIsLearnedAsBefore) {
    Clips ex;
    for (int p = 0; p < 3; ++p)
        for (int take = 0; take < 3; ++take) {
            std::vector<PatternCode> c = walk(38 + 2 * p + take, 0, false);
            for (std::size_t i = 10 + take; i < 20; ++i) c[i] |= bit(0) | bit(1);  // F1 and F2: a mirror pair
            ex.add(c, performer_name(p));
        }
    LearnChoice choice;
    const Pattern p = learn(ex.learn_clips(), {}, choice);
    EXPECT_FALSE(choice.mirror_negatives) << choice.why;
    EXPECT_EQ(choice.chosen.features, PatternFeatures::directional51) << choice.why;
    EXPECT_NE(choice.why.find("agrees exactly in the 51"), std::string::npos) << choice.why;
    std::vector<float> rest;
    for (const ClipColumns& c : ex.columns) {
        float nearest = 1e9f;
        for (const auto& h : at_rest_poses(c[2], PatternFeatures::directional51))
            nearest = std::min(nearest, min_distance(tmpl(p), h));
        rest.push_back(nearest);
    }
    const std::vector<float>& d = tmpl(p).example_distances;
    EXPECT_FLOAT_EQ(tmpl(p).threshold, std::min({choose_threshold(d, {}), choose_threshold(d, rest),
                                                 0.5f * *std::min_element(rest.begin(), rest.end())}));
}

// Sim's turning walks: learned in the 51 from performers 1-3's left turns alone, the
// pattern finds performer 4's left turns and none of its right turns. (With the set left
// to learn, it keeps the 39, which rejects these mirror images as well: sim's right turn
// starts on the same foot as its left turn, its mirror image on the other.)
TEST(MirrorNegatives, SimLeftTurnsFromExamplesAloneMissTheRightTurns) {
    const std::vector<PatternFeatures> sets = {PatternFeatures::templates39, PatternFeatures::directional51};
    std::vector<ClipColumns> columns;
    std::vector<std::string> performer;
    std::vector<sim::Action> action;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        const sim::Session s = sim::make_session(sim::spec_for_duration(
            {sim::Action::walk_turn_left, sim::Action::walk, sim::Action::walk_turn_right}, 40, seed));
        const RigMap rig = map_rig(s.motion.skeleton, "sim");
        const Poses poses = compute_poses(s.motion, rig);
        const BodyUnits units = rest_body_units(s.motion.skeleton, rig);
        const int k = decimation_for(s.motion.fps);
        ClipColumns whole(3);
        for (PatternFeatures set : sets) whole[static_cast<std::size_t>(set)] = pattern_codes(set, poses, units);
        for (const sim::Label& l : s.labels) {
            ClipColumns c(3);
            for (PatternFeatures set : sets) {
                const auto& w = whole[static_cast<std::size_t>(set)];
                c[static_cast<std::size_t>(set)] = decimate(
                    std::span(w).subspan(static_cast<std::size_t>(l.start), static_cast<std::size_t>(l.end - l.start)),
                    k);
            }
            columns.push_back(std::move(c));
            performer.push_back(std::to_string(seed));
            action.push_back(l.action);
        }
    }
    std::vector<LearnClip> ex;
    for (std::size_t i = 0; i < columns.size(); ++i)
        if (performer[i] != "4" && action[i] == sim::Action::walk_turn_left) ex.push_back({&columns[i], performer[i]});
    ASSERT_GE(ex.size(), 3u);
    LearnChoice choice;
    Pattern p;
    LearnTemplateJob job;
    job.name = "turn-left";
    job.examples = ex;
    job.options.features = PatternFeatures::directional51;
    job.pattern = &p;
    job.choice = &choice;
    job.Run();
    EXPECT_TRUE(choice.mirror_negatives) << choice.why;
    EXPECT_GT(tmpl(p).threshold, 0.01f) << "not squeezed to the examples themselves";
    int left = 0, found = 0, right = 0, wrong = 0;
    for (std::size_t i = 0; i < columns.size(); ++i) {
        if (performer[i] != "4" || action[i] == sim::Action::walk) continue;
        const bool hit = min_distance(tmpl(p), columns[i][2]) <= tmpl(p).threshold;
        (action[i] == sim::Action::walk_turn_left ? left : right)++;
        (action[i] == sim::Action::walk_turn_left ? found : wrong) += hit;
    }
    ASSERT_GE(left, 1);
    ASSERT_GE(right, 1);
    EXPECT_EQ(found, left);
    EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace kinedex::test
