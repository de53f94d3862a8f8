// The direction tracker's forearm swings (the gestures22 set: gestures20 and each forearm
// swinging back and forth across the body) on constructed motion worked out by hand (the
// T-pose of test_support: the upper arms out sideways, +x its left, +z forward, each forearm
// set at an angle in the plane of the shoulders and the vertical), each also turned about
// the vertical, moved and scaled (the feature is relational: the same bits); mirrored; on
// sim waves against the sim's other actions; and the set by name, through the index, the
// files and the stream, live as offline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/index_frames.hpp"
#include "kinedex/core/offline/mirror.hpp"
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

constexpr float kForearm = 0.26f;  // the T-pose's elbow to wrist
constexpr DirectionCode kRightSwing = DirectionCode{1} << kForearmSwingBit;
constexpr DirectionCode kLeftSwing = DirectionCode{1} << (kForearmSwingBit + 1);
constexpr DirectionCode kSwings = kRightSwing | kLeftSwing;
constexpr float kRadiansPerDegree = std::numbers::pi_v<float> / 180;

// How a forearm is held: its angle across the body (degrees, 0 straight up, + towards the
// body's left) in the plane of the shoulders and the vertical; `ahead`, the share of its
// length pointing forward (out of that plane); `hanging`, pointing down instead of up.
struct Forearm {
    float deg = 0, ahead = 0;
    bool hanging = false;
};

Vec3 wrist_at(const Vec3& elbow, const Forearm& f) {
    const float in = kForearm * std::sqrt(1 - f.ahead * f.ahead);
    const float up = in * std::cos(f.deg * kRadiansPerDegree) * (f.hanging ? -1.0f : 1.0f);
    return elbow + Vec3{in * std::sin(f.deg * kRadiansPerDegree), up, kForearm * f.ahead};
}

// The T-pose with each forearm held as given (the fingers beyond the wrist, along it).
Pose forearms(const Forearm& right, const Forearm& left) {
    Pose p = t_pose();
    p[rwrist] = wrist_at(p[relbow], right);
    p[lwrist] = wrist_at(p[lelbow], left);
    p[rfingers] = p[rwrist] + (p[rwrist] - p[relbow]) * 0.7f;
    p[lfingers] = p[lwrist] + (p[lwrist] - p[lelbow]) * 0.7f;
    return p;
}

// A triangle wave: from -amplitude to +amplitude and back, `period` seconds a cycle, so the
// angle moves at 4 amplitude / period degrees a second throughout.
float triangle(double t, float amplitude, double period) {
    const double u = t / period - std::floor(t / period);
    return static_cast<float>(amplitude * (u < 0.5 ? 4 * u - 1 : 3 - 4 * u));
}

// The right forearm swung by `swing(t)` (the left held raised and still), `seconds` at
// `fps`: every frame's two swing bits, and the last frame's values.
template <class Swing>
std::vector<DirectionCode> swinging(double fps, const Placement& at, double seconds, Swing swing,
                                    DirectionValues* last = nullptr) {
    DirectionFeatureTracker tracker(body_units(at(t_pose()).data()), fps);
    std::vector<DirectionCode> out;
    const int frames = static_cast<int>(std::lround(seconds * fps));
    for (int f = 0; f < frames; ++f) out.push_back(tracker.step(at(forearms(swing(f / fps), {})).data()) & kSwings);
    if (last) *last = tracker.values();
    return out;
}

TEST(ForearmSwing, TheSwingIsTheAnglesPathLessItsNetChangePerSecond) {
    // 25 degrees each way, 0.4 s a cycle: 250 degrees a second; the 0.8 s window holds two
    // whole cycles from its second on, so the net change is 0 and the swing is the rate.
    for (double fps : {30.0, 120.0, 25.0}) {
        for (const Placement& at : kPlacements) {
            DirectionValues v;
            const auto codes = swinging(
                fps, at, 2.0, [](double t) { return Forearm{triangle(t, 25, 0.4)}; }, &v);
            EXPECT_NEAR(v.rforearm_swing, 250, 250 * 0.03) << fps << " Hz";
            EXPECT_EQ(v.lforearm_swing, 0) << "the left forearm held still";
            EXPECT_EQ(codes.back(), kRightSwing);
        }
    }
    // A forearm turned steadily (no back and forth) swings not at all.
    DirectionValues v;
    swinging(
        30, kPlacements[0], 1.0, [](double t) { return Forearm{static_cast<float>(-40 + 60 * t)}; }, &v);
    EXPECT_NEAR(v.rforearm_swing, 0, 0.5);
}

TEST(ForearmSwing, OnForAWavingForearmOffForAStillOrSlowOne) {
    for (const Placement& at : kPlacements) {
        // A wave: 20 degrees each way at 2 Hz (160 degrees a second), on within the window.
        const auto wave = swinging(30, at, 2.0, [](double t) {
            return Forearm{static_cast<float>(20 * std::sin(2 * std::numbers::pi * 2 * t))};
        });
        for (std::size_t f = 24; f < wave.size(); ++f) EXPECT_EQ(wave[f], kRightSwing) << f;
        // Held still (tilted) and swayed slowly (2 degrees each way at 1 Hz: 8 degrees a
        // second, under the 20): never.
        for (DirectionCode c : swinging(30, at, 2.0, [](double) { return Forearm{30}; })) EXPECT_EQ(c, 0u);
        for (DirectionCode c : swinging(30, at, 2.0, [](double t) {
                 return Forearm{static_cast<float>(2 * std::sin(2 * std::numbers::pi * t))};
             }))
            EXPECT_EQ(c, 0u);
        // 30 degrees a second back and forth (6 degrees each way, 0.8 s a cycle): on.
        EXPECT_EQ(swinging(30, at, 2.0, [](double t) { return Forearm{triangle(t, 6, 0.8)}; }).back(), kRightSwing);
    }
}

TEST(ForearmSwing, AHangingOrForwardPointingForearmCountsNothing) {
    for (const Placement& at : kPlacements) {
        // The same wave with the forearm hanging (a walk's arm): not a wave.
        for (DirectionCode c : swinging(30, at, 2.0, [](double t) {
                 return Forearm{static_cast<float>(20 * std::sin(2 * std::numbers::pi * 2 * t)), 0, true};
             }))
            EXPECT_EQ(c, 0u);
        // Pointing ahead, 0.4 of its length in the plane (under kSwingInPlane): its angle
        // there swings widely, and counts nothing.
        for (DirectionCode c : swinging(30, at, 2.0, [](double t) {
                 return Forearm{static_cast<float>(60 * std::sin(2 * std::numbers::pi * 2 * t)), 0.92f};
             }))
            EXPECT_EQ(c, 0u);
        // 0.6 of its length in the plane: counts.
        EXPECT_EQ(swinging(30, at, 2.0,
                           [](double t) {
                               return Forearm{static_cast<float>(20 * std::sin(2 * std::numbers::pi * 2 * t)), 0.8f};
                           })
                      .back(),
                  kRightSwing);
    }
}

TEST(ForearmSwing, HysteresisHoldsItBetweenItsThresholds) {
    // On at 250 degrees a second, then a swing of 17.5 (3.5 degrees each way, 0.8 s a
    // cycle: the window holds one whole cycle, so no net change): between off (15) and on
    // (20), it stays on; from off it never comes on. (The slow swing starts where the fast
    // one ended, at -25 degrees.)
    const auto fast_then_slow = [](double t) {
        return Forearm{t < 1.6 ? triangle(t, 25, 0.4) : triangle(t - 1.6, 3.5, 0.8) - 21.5f};
    };
    const auto held = swinging(30, kPlacements[0], 4.0, fast_then_slow);
    for (std::size_t f = 24; f < held.size(); ++f) EXPECT_EQ(held[f], kRightSwing) << f;
    for (DirectionCode c : swinging(30, kPlacements[0], 4.0, [](double t) { return Forearm{triangle(t, 3.5, 0.8)}; }))
        EXPECT_EQ(c, 0u);
}

TEST(ForearmSwing, TheMirrorImageSwingsTheOtherForearm) {
    // The pose mirrored (x negated, left and right exchanged): the left forearm's swing.
    const auto mirror_pose = [](const Pose& p) {
        Pose m;
        for (int j = 0; j < static_cast<int>(kJointCount); ++j) m[j] = {-p[j].x, p[j].y, p[j].z};
        const std::pair<Joint, Joint> sides[] = {{lhip, rhip},     {lknee, rknee},         {lankle, rankle},
                                                 {ltoes, rtoes},   {lclavicle, rclavicle}, {lshoulder, rshoulder},
                                                 {lelbow, relbow}, {lwrist, rwrist},       {lfingers, rfingers}};
        for (const auto& [l, r] : sides) std::swap(m[l], m[r]);
        return m;
    };
    DirectionFeatureTracker tracker(body_units(t_pose().data()), 30);
    DirectionCode last = 0;
    for (int f = 0; f < 60; ++f) last = tracker.step(mirror_pose(forearms({triangle(f / 30.0, 25, 0.4)}, {})).data());
    EXPECT_EQ(last & kSwings, kLeftSwing);
    EXPECT_EQ(kDirectionMirror[kForearmSwingBit], kForearmSwingBit + 1);
    EXPECT_EQ(kDirectionMirror[kForearmSwingBit + 1], kForearmSwingBit);
}

TEST(ForearmSwing, TheSetByNameRegionsMirrorAndFrameCode) {
    EXPECT_EQ(parse_pattern_features("gestures22"), PatternFeatures::gestures22);
    EXPECT_EQ(feature_set_name(PatternFeatures::gestures22), "gestures22");
    EXPECT_EQ(feature_count(PatternFeatures::gestures22), 22);
    EXPECT_EQ(kDirectionFeatureNames[kForearmSwingBit], "rforearm_swinging");
    EXPECT_EQ(kDirectionFeatureNames[kForearmSwingBit + 1], "lforearm_swinging");
    for (int f = 0; f < kGestureFeatureCount; ++f)
        EXPECT_EQ(pattern_feature_name(PatternFeatures::gestures22, f), kDirectionFeatureNames[f]);
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gestures22, 20), "rforearm_swinging");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gestures22, 21), "lforearm_swinging");
    // Regions: gestures20's, the swings upper.
    for (FeatureSet r : {FeatureSet::lower, FeatureSet::upper, FeatureSet::mixed})
        EXPECT_EQ(region_mask(PatternFeatures::gestures22, r) & 0xFFFFF, region_mask(PatternFeatures::gestures20, r));
    EXPECT_EQ(region_mask(PatternFeatures::gestures22, FeatureSet::upper) >> 20, 3u);
    EXPECT_EQ(region_mask(PatternFeatures::gestures22, FeatureSet::lower) >> 20, 0u);
    EXPECT_EQ(region_mask(PatternFeatures::gestures22, FeatureSet::mixed) >> 20, 0u);
    // Mirror: right and left swings exchanged, the twenty as gestures20's.
    EXPECT_EQ(mirror_code(PatternFeatures::gestures22, PatternCode{1} << 20 | PatternCode{1} << 10),
              PatternCode{1} << 21 | PatternCode{1} << 11);
    EXPECT_EQ(mirror_code(PatternFeatures::gestures22, PatternCode{1} << 21), PatternCode{1} << 20);
    // A frame's code: the tracker's first twenty and bits 24-25; gestures20 and gait12
    // without the swings.
    const DirectionCode tracker = 1u | 1u << 19 | 1u << kQuickStepBit | kRightSwing;
    const PatternFrame frame{0, 0, tracker};
    EXPECT_EQ(frame.code(PatternFeatures::gestures22), PatternCode{1} | PatternCode{1} << 19 | PatternCode{1} << 20);
    EXPECT_EQ(frame.code(PatternFeatures::gestures20), PatternCode{1} | PatternCode{1} << 19);
    EXPECT_EQ(frame.code(PatternFeatures::gait12), PatternCode{1} | PatternCode{1} << 11);
}

// A sim session of waves among the sim's other actions, for performer `seed`.
sim::Session wave_session(std::uint64_t seed) {
    sim::SessionSpec spec;
    spec.seed = seed;
    spec.idle_between = 2.0;
    for (int i = 0; i < 2; ++i)
        for (sim::Action a : {sim::Action::wave, sim::Action::walk, sim::Action::arms_raised, sim::Action::punch,
                              sim::Action::wave, sim::Action::jog, sim::Action::clap, sim::Action::squat})
            spec.actions.push_back(a);
    return sim::make_session(spec);
}

// The sim's wave swings the right forearm (35 degrees each way at 1.6 Hz and the
// performer's speed): the right swing on in most of its frames, the left never; the walk,
// the jog and the squat swing neither forearm. Not asserted: the sim's raise of both arms
// goes up and straight down again within 1.6 s, one reversal of a raised forearm within
// the window, which the swing counts (as in bandai2's quick raises, docs/design.md, "The
// gestures22 set"); the punch and the clap move the forearms across the body.
TEST(ForearmSwing, SimWavesSwingTheRightForearmOtherActionsNeither) {
    for (std::uint64_t seed : {1, 2, 3}) {
        const sim::Session s = wave_session(seed);
        RigMap rig = map_rig(s.motion.skeleton, "sim");
        const auto codes =
            compute_direction_features(compute_poses(s.motion, rig), rest_body_units(s.motion.skeleton, rig));
        for (const sim::Label& l : s.labels) {
            int right = 0, left = 0;
            for (int f = l.start; f < l.end; ++f)
                right += (codes[f] & kRightSwing) != 0, left += (codes[f] & kLeftSwing) != 0;
            const int n = l.end - l.start;
            const std::string what = std::string(sim::action_name(l.action)) + " seed " + std::to_string(seed);
            if (l.action == sim::Action::wave) {
                EXPECT_GE(right, n / 2) << what;
                EXPECT_EQ(left, 0) << what;
            } else if (l.action == sim::Action::walk || l.action == sim::Action::jog ||
                       l.action == sim::Action::squat) {
                EXPECT_EQ(right, 0) << what;
                EXPECT_EQ(left, 0) << what;
            }
        }
    }
}

// Patterns in gestures22 learned on performers 1 and 2's waves, the other actions as
// negatives: on performer 3 the live stream fires exactly what search finds, on waves only.
TEST(ForearmSwing, ALearnedWaveFiresLiveAsOfflineOnWavesOnly) {
    const std::vector<Pattern> ps = {
        learn_sim_action("wave", {wave_session(1), wave_session(2)}, sim::Action::wave, PatternFeatures::gestures22)};
    const sim::Session held = wave_session(3);
    const std::vector<Fire> offline = offline_fires(ps, held.motion);
    EXPECT_EQ(replay_fires(ps, held.motion), offline);
    int on_waves = 0;
    for (const auto& [pattern, frame] : offline) {
        const auto label = label_of_fire(held, frame);
        ASSERT_NE(label, held.labels.end()) << "a fire outside any action, frame " << frame;
        EXPECT_EQ(label->action, sim::Action::wave) << sim::action_name(label->action) << " at frame " << frame;
        on_waves += label->action == sim::Action::wave;
    }
    EXPECT_GE(on_waves, 3) << "of the four waves";
    expect_same_through_file(ps[0], PatternFeatures::gestures22);
}

// The index's gestures22: its DIR1, HND1 and SWG1 runs give back every frame's code, as
// computed from the poses; the file without SWG1 (written before it) is the file less that
// section, reads, answers gestures20 and says to rebuild for gestures22.
TEST(ForearmSwing, TheIndexKeepsThemAndOldIndexesSayToRebuild) {
    const sim::Session s = wave_session(5);
    const IndexedMotion indexed = indexed_motion(s.motion, "swings");
    const Poses& poses = indexed.poses;
    const BodyUnits& units = indexed.units;
    const Index built = build_index({indexed.features});
    const Index index = decode_index("swings.kdx", encode_index(built));
    ASSERT_TRUE(index.has_swings);
    const std::vector<PatternCode> codes = pattern_codes(PatternFeatures::gestures22, poses, units);
    EXPECT_EQ(pattern_frames_of(index, 0, PatternFeatures::gestures22), codes);
    EXPECT_NE(std::count_if(codes.begin(), codes.end(), [](PatternCode c) { return c >> kSwingBit != 0; }), 0)
        << "the session swings a forearm";
    Index old = built;
    old.has_swings = false;
    old.swings.clear();
    const std::string bytes = encode_index(built), old_bytes = encode_index(old);
    EXPECT_EQ(bytes.size(), old_bytes.size() + swing_section_bytes(built));
    EXPECT_EQ(bytes.substr(20, old_bytes.size() - 20), old_bytes.substr(20));
    const Index read_old = decode_index("old.kdx", old_bytes);
    EXPECT_FALSE(read_old.has_swings);
    EXPECT_EQ(pattern_frames_of(read_old, 0, PatternFeatures::gestures20),
              pattern_codes(PatternFeatures::gestures20, poses, units));
    EXPECT_THROW(pattern_frames_of(read_old, 0, PatternFeatures::gestures22), std::invalid_argument);
}

}  // namespace
}  // namespace kinedex::test
