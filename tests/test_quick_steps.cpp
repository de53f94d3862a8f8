// The direction tracker's quick steps (the gait12 set: gait11 and the last step shorter than
// 0.45 s) on constructed motion worked out by hand (the T-pose of test_support: femurs of
// 0.43, +x its left, +z forward, the feet swung fore and aft), each also turned about the
// vertical, moved and scaled (the feature is relational: the same bits); on sim walks and
// jogs; and the set by name, through the index, the files and the stream, live as offline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/index_frames.hpp"
#include "kinedex/core/offline/mirror.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/direction_features.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/stream_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

constexpr float kFemur = 0.43f;  // the T-pose's hip to knee
constexpr DirectionCode kQuick = DirectionCode{1} << kQuickStepBit;

// The T-pose with the left foot (ankle and toes) `lead` femur lengths ahead of the right
// along the facing, half of it each way.
Pose feet_apart(float lead) {
    Pose p = t_pose();
    const float half = lead * kFemur / 2;
    p[lankle].z += half, p[ltoes].z += half;
    p[rankle].z -= half, p[rtoes].z -= half;
    return p;
}

// Stepping: the lead swung as amplitude * cos(pi t / step) for `seconds`, so that the feet
// pass each other every `step` seconds from step / 2 on; then held where it was.
std::vector<DirectionCode> stepping(double fps, const Placement& at, double step, double seconds, double held = 0,
                                    float amplitude = 0.8f, DirectionValues* last = nullptr) {
    DirectionFeatureTracker tracker(body_units(at(t_pose()).data()), fps);
    std::vector<DirectionCode> out;
    const int frames = static_cast<int>(std::lround((seconds + held) * fps));
    for (int f = 0; f < frames; ++f) {
        const double t = std::min(f / fps, seconds);
        const auto lead = static_cast<float>(amplitude * std::cos(std::numbers::pi * t / step));
        out.push_back(tracker.step(at(feet_apart(lead)).data()) & kQuick);
    }
    if (last) *last = tracker.values();
    return out;
}

// The first frame from which the feature stays on to frame `until` (exclusive), or -1.
int on_from(const std::vector<DirectionCode>& codes, int until) {
    int first = -1;
    for (int f = 0; f < until; ++f) {
        if (codes[f] == 0)
            first = -1;
        else if (first < 0)
            first = f;
    }
    return first;
}

TEST(QuickSteps, OnOnceTheLastStepTookLessThanItsThreshold) {
    for (const Placement& at : kPlacements) {
        // Steps of 0.4 s: the feet pass at 0.2, 0.6, 1.0 s...; the second passing measures a
        // step (0.4 s < 0.45: on) as soon as the new leading foot is 0.1 fl ahead.
        const auto quick = stepping(30, at, 0.4, 3);
        const int from = on_from(quick, static_cast<int>(quick.size()));
        EXPECT_GE(from, 18) << "the second passing, at 0.6 s";
        EXPECT_LE(from, 20);
        for (int f = 0; f < 18; ++f) EXPECT_EQ(quick[f], 0u) << f;
        // Steps of 0.5 s (a walk's): never.
        for (DirectionCode c : stepping(30, at, 0.5, 3)) EXPECT_EQ(c, 0u);
    }
    // The step's time, interpolated between frames, at any rate.
    for (double fps : {30.0, 120.0, 25.0}) {
        DirectionValues v;
        stepping(fps, kPlacements[0], 0.42, 2.1, 0, 0.8f, &v);
        EXPECT_NEAR(v.step_s, 0.42, 0.004) << fps << " Hz";
        const double last = static_cast<double>(std::lround(2.1 * fps) - 1) / fps;
        EXPECT_NEAR(v.lead, 0.8 * std::cos(std::numbers::pi * last / 0.42), 1e-4) << "the left foot ahead, in fl";
    }
}

TEST(QuickSteps, OffOnceTheStepUnderWayHasLastedThatLong) {
    for (const Placement& at : kPlacements) {
        // Stepping quickly for 2 s, then the feet still (one ahead): off 0.45 s after the
        // last passing (at 1.8 s), at 2.25 s.
        const auto stopping = stepping(30, at, 0.4, 2, 1);
        EXPECT_EQ(stopping[60], kQuick) << "2.0 s";
        EXPECT_EQ(stopping[66], kQuick) << "2.2 s";
        for (std::size_t f = 68; f < stopping.size(); ++f) EXPECT_EQ(stopping[f], 0u) << f;
    }
}

TEST(QuickSteps, FeetWithinTheDeadBandTakeNoStep) {
    for (const Placement& at : kPlacements) {
        // A shuffle of 0.09 fl each way (less than 0.1 ahead) at 0.2 s a swing: no step.
        for (DirectionCode c : stepping(30, at, 0.2, 3, 0, 0.09f)) EXPECT_EQ(c, 0u);
        // 0.2 fl each way: steps.
        const auto steps = stepping(30, at, 0.2, 3, 0, 0.2f);
        EXPECT_EQ(steps.back(), kQuick);
    }
}

TEST(QuickSteps, TheSetByNameRegionsMirrorAndFrameCode) {
    EXPECT_EQ(parse_pattern_features("gait12"), PatternFeatures::gait12);
    EXPECT_EQ(feature_set_name(PatternFeatures::gait12), "gait12");
    EXPECT_EQ(feature_count(PatternFeatures::gait12), 12);
    EXPECT_EQ(kDirectionFeatureNames[kQuickStepBit], "quick_steps");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gait12, 0), "turning_left");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gait12, 10), "flight");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gait12, 11), "quick_steps");
    const PatternCode all = (PatternCode{1} << 12) - 1;
    const PatternCode lower = region_mask(PatternFeatures::gait12, FeatureSet::lower);
    const PatternCode mixed = region_mask(PatternFeatures::gait12, FeatureSet::mixed);
    EXPECT_EQ(lower | mixed, all);
    EXPECT_EQ(lower & mixed, 0u);
    EXPECT_EQ(lower & (PatternCode{1} << 11), PatternCode{1} << 11) << "quick steps are the legs'";
    EXPECT_EQ(region_mask(PatternFeatures::gait12, FeatureSet::upper), all) << "no feature of the upper body";
    // Mirror: turning left becomes right; quick steps stay.
    EXPECT_EQ(mirror_code(PatternFeatures::gait12, PatternCode{1} | PatternCode{1} << 11),
              PatternCode{2} | PatternCode{1} << 11);
    EXPECT_EQ(kDirectionMirror[kQuickStepBit], kQuickStepBit);
    // A frame's code: gait11's and the tracker's bit 23; gait11 and gestures20 without it.
    const DirectionCode tracker = 1u | 1u << 10 | 1u << 22 | kQuick;
    const PatternFrame frame{0, 0, tracker};
    EXPECT_EQ(frame.code(PatternFeatures::gait12), PatternCode{1} | PatternCode{1} << 10 | PatternCode{1} << 11);
    EXPECT_EQ(frame.code(PatternFeatures::gait11), PatternCode{1} | PatternCode{1} << 10);
    EXPECT_EQ(frame.code(PatternFeatures::gestures20), PatternCode{1} | PatternCode{1} << 10);
}

// A sim session of walks and jogs, and actions in place, for performer `seed`.
sim::Session step_session(std::uint64_t seed) {
    sim::SessionSpec spec;
    spec.seed = seed;
    spec.idle_between = 2.0;
    for (int i = 0; i < 2; ++i)
        for (sim::Action a : {sim::Action::walk, sim::Action::jog, sim::Action::wave, sim::Action::squat,
                              sim::Action::jog, sim::Action::walk, sim::Action::punch})
            spec.actions.push_back(a);
    return sim::make_session(spec);
}

// A sim walk's or jog's step time, from the sim's definition: a stride of 1.1 s (walk) or
// 0.7 s (jog) over the performance's speed, which also divides its nominal duration (2.4 s,
// 2.1 s) into the label's; 0 for the other actions.
double sim_step_seconds(const sim::Label& l, double fps) {
    const double seconds = (l.end - l.start) / fps;
    if (l.action == sim::Action::walk) return 0.55 * seconds / 2.4;
    if (l.action == sim::Action::jog) return 0.35 * seconds / 2.1;
    return 0;
}

// The sim's jogs (0.28-0.44 s a step) step quickly, its walks of 0.5 s a step or slower
// (of 0.44-0.69 s) and nothing in place do not: a walk nearer 0.45 s may, the sim's left and
// right steps not quite equal.
constexpr double kSimSlowWalkS = 0.5;
TEST(QuickSteps, SimJogsStepQuicklyWalksAndActionsInPlaceDoNot) {
    for (std::uint64_t seed : {1, 2, 3, 4}) {
        const sim::Session s = step_session(seed);
        RigMap rig = map_rig(s.motion.skeleton, "sim");
        const auto codes =
            compute_direction_features(compute_poses(s.motion, rig), rest_body_units(s.motion.skeleton, rig));
        for (const sim::Label& l : s.labels) {
            int quick = 0;
            for (int f = l.start; f < l.end; ++f) quick += (codes[f] & kQuick) != 0;
            const int n = l.end - l.start;
            const std::string what = std::string(sim::action_name(l.action)) + " seed " + std::to_string(seed);
            const double step = sim_step_seconds(l, s.motion.fps);
            if (l.action == sim::Action::jog) {
                EXPECT_GE(quick, n / 2) << what;
            } else if (l.action != sim::Action::walk || step >= kSimSlowWalkS) {
                EXPECT_EQ(quick, 0) << what << ", steps of " << step << " s";
            }
        }
    }
}

// Patterns in gait12 learned on performers 1 and 2's jogs (performer 2 jogs too slowly for
// travelling_fast, test_gait_features.cpp, but steps quickly), the other actions as
// negatives: on performer 3 the live stream fires exactly what search finds, and only on jogs
// (or a walk stepping as quickly).
TEST(QuickSteps, ALearnedJogFiresLiveAsOfflineOnJogsOnly) {
    const std::vector<Pattern> ps = {
        learn_sim_action("jog", {step_session(1), step_session(2)}, sim::Action::jog, PatternFeatures::gait12)};
    const sim::Session held = step_session(3);
    const std::vector<Fire> offline = offline_fires(ps, held.motion);
    EXPECT_EQ(replay_fires(ps, held.motion), offline);
    int on_jogs = 0;
    for (const auto& [pattern, frame] : offline) {
        const auto label = label_of_fire(held, frame);
        ASSERT_NE(label, held.labels.end()) << "a fire outside any action, frame " << frame;
        // A jog, or a walk stepping as quickly as one (the sim's fastest: the test above).
        if (label->action != sim::Action::jog) {
            EXPECT_TRUE(label->action == sim::Action::walk && sim_step_seconds(*label, held.motion.fps) < kQuickStepS)
                << sim::action_name(label->action) << " at frame " << frame;
        }
        on_jogs += label->action == sim::Action::jog;
    }
    EXPECT_GE(on_jogs, 3) << "of the four jogs";
    expect_same_through_file(ps[0], PatternFeatures::gait12);
}

// The index's gait12: its DIR1, GAI1 and STP1 runs give back every frame's code, as
// computed from the poses; the file without STP1 (written before it) is the file less that
// section, reads, answers gait11 and says to rebuild for gait12.
TEST(QuickSteps, TheIndexKeepsThemAndOldIndexesSayToRebuild) {
    const sim::Session s = step_session(5);
    const IndexedMotion indexed = indexed_motion(s.motion, "steps");
    const Poses& poses = indexed.poses;
    const BodyUnits& units = indexed.units;
    const MotionFeatures& m = indexed.features;
    // Without gestures22's SWG1 (written after STP1): STP1 last.
    Index built = build_index({m});
    built.has_swings = false;
    built.swings.clear();
    const Index index = decode_index("steps.kdx", encode_index(built));
    ASSERT_TRUE(index.has_steps);
    const std::vector<PatternCode> twelve = pattern_codes(PatternFeatures::gait12, poses, units);
    EXPECT_EQ(pattern_frames_of(index, 0, PatternFeatures::gait12), twelve);
    EXPECT_NE(std::count_if(twelve.begin(), twelve.end(), [](PatternCode c) { return c >> kCadenceBit != 0; }), 0)
        << "the session has quick steps";
    Index old = built;
    old.has_steps = false;
    old.steps.clear();
    const std::string bytes = encode_index(built), old_bytes = encode_index(old);
    EXPECT_EQ(bytes.size(), old_bytes.size() + step_section_bytes(built));
    EXPECT_EQ(bytes.substr(20, old_bytes.size() - 20), old_bytes.substr(20));
    const Index read_old = decode_index("old.kdx", old_bytes);
    EXPECT_FALSE(read_old.has_steps);
    EXPECT_EQ(pattern_frames_of(read_old, 0, PatternFeatures::gait11),
              pattern_codes(PatternFeatures::gait11, poses, units));
    EXPECT_THROW(pattern_frames_of(read_old, 0, PatternFeatures::gait12), std::invalid_argument);
}

}  // namespace
}  // namespace kinedex::test
