// The direction tracker's three gait features (the gait11 set: travelling fast, no foot
// planted, flight) on constructed motion worked out by hand (the T-pose of test_support:
// femurs of 0.43, +x its left, +z forward), each also turned about the vertical, moved and
// scaled (the features are relational: the same bits); on sim walks and jogs; and the set
// through the index, the files and the stream, live as offline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/index_frames.hpp"
#include "kinedex/core/offline/mirror.hpp"
#include "kinedex/core/offline/motion_setup.hpp"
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

DirectionCode G(std::string_view name) {
    for (int d = 0; d < kTrackerFeatureCount; ++d)
        if (kDirectionFeatureNames[d] == name) return static_cast<DirectionCode>(1u << d);
    ADD_FAILURE() << "no direction feature " << name;
    return 0;
}
const DirectionCode kGait = G("travelling_fast") | G("no_foot_planted") | G("flight");

// Each frame's gait features of the poses frame(f) at fps under a placement.
template <class Frame>
std::vector<DirectionCode> gait(int frames, double fps, const Placement& at, Frame&& frame,
                                DirectionCode features = kGait) {
    DirectionFeatureTracker tracker(body_units(at(t_pose()).data()), fps);
    std::vector<DirectionCode> out;
    for (int f = 0; f < frames; ++f) out.push_back(tracker.step(at(frame(f)).data()) & features);
    return out;
}

// The T-pose moved by displacement(f) (metres) at frame f.
template <class Displacement>
auto moved(Displacement displacement) {
    return [=](int f) {
        Pose p = t_pose();
        for (Vec3& j : p) j = j + displacement(f);
        return p;
    };
}

// Travelling at `speeds[i]` femur lengths a second (forward) for `frames` frames each, at 30 Hz.
std::vector<DirectionCode> travelling(const Placement& at, std::initializer_list<float> speeds, int frames) {
    std::vector<float> z{0};
    for (float s : speeds)
        for (int f = 0; f < frames; ++f) z.push_back(z.back() + s * kFemur / 30);
    return gait(static_cast<int>(z.size()), 30, at, moved([&](int f) {
                    return Vec3{0, 0, z[f]};
                }),
                G("travelling_fast"));
}

TEST(GaitFeatures, TravellingFastIsTheRootsHorizontalSpeedInFemurLengthsASecond) {
    for (const Placement& at : kPlacements) {
        // 5 fl/s (at least 4.5, on) from the second frame; 4.2 (between off 4 and on) from rest not.
        const auto fast = travelling(at, {5}, 30);
        EXPECT_EQ(fast[0], 0u);
        for (std::size_t f = 1; f < fast.size(); ++f) EXPECT_EQ(fast[f], G("travelling_fast")) << f;
        for (DirectionCode c : travelling(at, {4.2f}, 30)) EXPECT_EQ(c, 0u);
        // Hysteresis: 4.2 after 5 stays on (the 0.5 s window's mean falls from 5 to 4.2); 3.6 ends it.
        const auto slowing = travelling(at, {5, 4.2f, 3.6f}, 30);
        for (int f = 1; f <= 60; ++f) EXPECT_EQ(slowing[f], G("travelling_fast")) << f;
        EXPECT_EQ(slowing.back(), 0u);
        // Sideways counts as much as forwards; rising does not (horizontal speed only).
        const float v = 5 * kFemur / 30;
        const auto sideways = gait(20, 30, at, moved([=](int f) { return Vec3{v * f, 0, 0}; }), G("travelling_fast"));
        EXPECT_EQ(sideways[19], G("travelling_fast"));
        const auto rising = gait(20, 30, at, moved([=](int f) { return Vec3{0, v * f, 0}; }), G("travelling_fast"));
        for (DirectionCode c : rising) EXPECT_EQ(c, 0u);
    }
    DirectionFeatureTracker tracker(body_units(t_pose().data()), 30.0);
    for (int f = 0; f < 20; ++f)
        tracker.step(moved([](int g) { return Vec3{0.3f * g / 30, 0, 0.4f * g / 30}; })(f).data());
    EXPECT_NEAR(tracker.values().travel_speed, 0.5f / kFemur, 1e-4) << "0.5 m/s over the femur";
}

// The T-pose moving forward at `speed` fl/s, the left foot (ankle and toes) kept where it
// was at frame 0 when `left_planted`.
auto stepping(float speed, bool left_planted) {
    return [=](int f) {
        Pose p = t_pose();
        const Vec3 d{0, 0, speed * kFemur * static_cast<float>(f) / 30};
        for (std::size_t j = 0; j < kJointCount; ++j)
            if (!left_planted || (j != lankle && j != ltoes)) p[j] = p[j] + d;
        return p;
    };
}

TEST(GaitFeatures, NoFootPlantedIsTheSlowerAnkleMoving) {
    for (const Placement& at : kPlacements) {
        // Both feet moving at 2 fl/s (at least 1.5, on); one of them planted: off.
        const auto both = gait(20, 30, at, stepping(2, false), G("no_foot_planted"));
        const auto one = gait(20, 30, at, stepping(2, true), G("no_foot_planted"));
        EXPECT_EQ(both[0], 0u);
        for (int f = 1; f < 20; ++f) {
            EXPECT_EQ(both[f], G("no_foot_planted")) << f;
            EXPECT_EQ(one[f], 0u) << f;
        }
        // 1.3 fl/s (between off 1.2 and on) from rest: off; after 2 fl/s: on.
        for (DirectionCode c : gait(20, 30, at, stepping(1.3f, false), G("no_foot_planted"))) EXPECT_EQ(c, 0u);
        std::vector<float> z{0};
        for (int f = 0; f < 40; ++f) z.push_back(z.back() + (f < 10 ? 2.0f : 1.3f) * kFemur / 30);
        const auto slowing = gait(41, 30, at, moved([&](int f) { return Vec3{0, 0, z[f]}; }), G("no_foot_planted"));
        EXPECT_EQ(slowing[40], G("no_foot_planted"));
    }
    DirectionFeatureTracker tracker(body_units(t_pose().data()), 30.0);
    for (int f = 0; f < 10; ++f) tracker.step(stepping(2, true)(f).data());
    EXPECT_NEAR(tracker.values().slower_foot, 0, 1e-6);
}

// The T-pose standing, with the left foot raised by `left` and the right by `right` metres
// (ankle and toes), the body by `body`.
Pose lifted(float left, float right, float body = 0) {
    Pose p = t_pose();
    for (Vec3& j : p) j.y += body;
    p[lankle].y += left, p[ltoes].y += left;
    p[rankle].y += right, p[rtoes].y += right;
    return p;
}

TEST(GaitFeatures, FlightIsBothFeetAboveTheTrailingGroundInFemurLengths) {
    for (const Placement& at : kPlacements) {
        // Standing 10 frames, then the body 0.06 up (0.14 fl, at least 0.1: on) for 10; one
        // foot raised 0.1 is no flight; 0.03 (0.07 fl, between off 0.05 and on) from standing
        // neither, but after a flight it still is; 0.01 (0.02 fl) ends it.
        const auto jump = gait(
            20, 30, at, [](int f) { return lifted(0, 0, f < 10 ? 0 : 0.06f); }, G("flight"));
        for (int f = 0; f < 20; ++f) EXPECT_EQ(jump[f], f < 10 ? 0u : G("flight")) << f;
        const auto hop = gait(
            20, 30, at, [](int f) { return lifted(f < 10 ? 0 : 0.1f, 0); }, G("flight"));
        for (DirectionCode c : hop) EXPECT_EQ(c, 0u);
        const auto low = gait(
            20, 30, at, [](int f) { return lifted(0, 0, f < 10 ? 0 : 0.03f); }, G("flight"));
        for (DirectionCode c : low) EXPECT_EQ(c, 0u);
        const auto landing = gait(
            30, 30, at,
            [](int f) {
                return lifted(0, 0, f < 10 ? 0 : f < 20 ? 0.06f : f < 25 ? 0.03f : 0.01f);
            },
            G("flight"));
        for (int f = 20; f < 25; ++f) EXPECT_EQ(landing[f], G("flight")) << f;
        for (int f = 25; f < 30; ++f) EXPECT_EQ(landing[f], 0u) << f;
        // Held up longer than the ground window (1 s): the feet are the ground.
        const auto held = gait(
            60, 30, at, [](int f) { return lifted(0, 0, f < 10 ? 0 : 0.06f); }, G("flight"));
        EXPECT_EQ(held[39], G("flight")) << "frame 9, the last standing, is 30 frames back";
        EXPECT_EQ(held[41], 0u);
    }
    DirectionFeatureTracker tracker(body_units(t_pose().data()), 30.0);
    tracker.step(lifted(0, 0).data());
    tracker.step(lifted(0.05f, 0.08f).data());
    EXPECT_NEAR(tracker.values().feet_above_ground, 0.05f / kFemur, 1e-4) << "the lower foot's rise";
}

TEST(GaitFeatures, TheSetByNameRegionsMirrorAndFrameCode) {
    EXPECT_EQ(parse_pattern_features("gait11"), PatternFeatures::gait11);
    EXPECT_EQ(feature_set_name(PatternFeatures::gait11), "gait11");
    EXPECT_EQ(feature_count(PatternFeatures::gait11), 11);
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gait11, 0), "turning_left");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gait11, 7), "moving_right");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gait11, 8), "travelling_fast");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gait11, 10), "flight");
    const PatternCode all = (PatternCode{1} << 11) - 1;
    const PatternCode lower = region_mask(PatternFeatures::gait11, FeatureSet::lower);
    const PatternCode mixed = region_mask(PatternFeatures::gait11, FeatureSet::mixed);
    EXPECT_EQ(lower | mixed, all);
    EXPECT_EQ(lower & mixed, 0u);
    EXPECT_EQ(lower & (PatternCode{1} << 10), PatternCode{1} << 10) << "flight is the legs'";
    EXPECT_EQ(region_mask(PatternFeatures::gait11, FeatureSet::upper), all) << "no feature of the upper body";
    // Mirror: turning left becomes right; the gait features stay.
    EXPECT_EQ(mirror_code(PatternFeatures::gait11, PatternCode{1} | PatternCode{1} << 8),
              PatternCode{2} | PatternCode{1} << 8);
    EXPECT_EQ(mirror_code(PatternFeatures::gait11, PatternCode{1} << 9 | PatternCode{1} << 10 | PatternCode{1} << 6),
              PatternCode{1} << 9 | PatternCode{1} << 10 | PatternCode{1} << 7);
    for (int d = 0; d < kTrackerFeatureCount; ++d) EXPECT_EQ(kDirectionMirror[kDirectionMirror[d]], d);
    // A frame's code: the tracker's bits 0-7 and 20-22; the hands' left out; gestures20 without the gait.
    const PatternFrame frame{0, 0, G("turning_left") | G("rhand_waving") | G("rhand_rising") | G("flight")};
    EXPECT_EQ(frame.code(PatternFeatures::gait11), PatternCode{1} | PatternCode{1} << 10);
    EXPECT_EQ(frame.code(PatternFeatures::gestures20), G("turning_left") | G("rhand_waving") | G("rhand_rising"));
    EXPECT_EQ(frame.code(PatternFeatures::directional51) >> kTemplateFeatureCount,
              G("turning_left") | G("rhand_waving"));
}

// A sim session of walks and jogs, jumps and hops, and actions in place for performer `seed`.
sim::Session gait_session(std::uint64_t seed) {
    sim::SessionSpec spec;
    spec.seed = seed;
    spec.idle_between = 2.0;
    for (int i = 0; i < 2; ++i)
        for (sim::Action a : {sim::Action::walk, sim::Action::jog, sim::Action::wave, sim::Action::jump,
                              sim::Action::jog, sim::Action::walk, sim::Action::squat, sim::Action::hop})
            spec.actions.push_back(a);
    return sim::make_session(spec);
}

// The sim's feet slide (no foot stays planted as a real one does), so no foot planted comes
// on in its walks too, only less than in its jogs. Performer 2 jogs slower than 4.5 fl/s.
TEST(GaitFeatures, SimJogsTravelFastWithFewerFeetPlantedThanWalksAndJumpsFly) {
    for (std::uint64_t seed : {1, 3, 4}) {
        const sim::Session s = gait_session(seed);
        RigMap rig = map_rig(s.motion.skeleton, "sim");
        const auto codes =
            compute_direction_features(compute_poses(s.motion, rig), rest_body_units(s.motion.skeleton, rig));
        double jog_unplanted = 1, walk_unplanted = 0;
        for (const sim::Label& l : s.labels) {
            int fast = 0, unplanted = 0, flight = 0;
            for (int f = l.start; f < l.end; ++f) {
                fast += (codes[f] & G("travelling_fast")) != 0;
                unplanted += (codes[f] & G("no_foot_planted")) != 0;
                flight += (codes[f] & G("flight")) != 0;
            }
            const int n = l.end - l.start;
            const double share = static_cast<double>(unplanted) / n;
            const std::string what = std::string(sim::action_name(l.action)) + " seed " + std::to_string(seed);
            switch (l.action) {
                case sim::Action::jog:
                    EXPECT_GE(fast, n / 2) << what;
                    jog_unplanted = std::min(jog_unplanted, share);
                    break;
                case sim::Action::walk:
                    EXPECT_EQ(fast + flight, 0) << what;
                    walk_unplanted = std::max(walk_unplanted, share);
                    break;
                case sim::Action::jump:
                case sim::Action::hop:
                    EXPECT_EQ(fast, 0) << what;
                    EXPECT_GE(flight, n / 10) << what;
                    break;
                default:
                    EXPECT_EQ(fast + flight, 0) << what;
            }
        }
        EXPECT_GT(jog_unplanted, walk_unplanted + 0.1) << "seed " << seed;
    }
}

// Patterns in gait11 learned on performers 1 and 3's jogs (the other actions as negatives;
// performer 2 jogs too slowly for travelling_fast, the test above):
// on performer 4 the live stream fires exactly what search finds, and only on jogs.
TEST(GaitFeatures, ALearnedJogFiresLiveAsOfflineOnJogsOnly) {
    const std::vector<Pattern> ps = {
        learn_sim_action("jog", {gait_session(1), gait_session(3)}, sim::Action::jog, PatternFeatures::gait11)};
    const sim::Session held = gait_session(4);
    const std::vector<Fire> offline = offline_fires(ps, held.motion);
    EXPECT_EQ(replay_fires(ps, held.motion), offline);
    int on_jogs = 0;
    for (const auto& [pattern, frame] : offline) {
        const auto label = label_of_fire(held, frame);
        ASSERT_NE(label, held.labels.end()) << "a fire outside any action, frame " << frame;
        EXPECT_EQ(label->action, sim::Action::jog) << "at frame " << frame;
        on_jogs += label->action == sim::Action::jog;
    }
    EXPECT_GE(on_jogs, 3) << "of the four jogs";  // performer 4's jogs are fast (the test above)
    expect_same_through_file(ps[0], PatternFeatures::gait11);
}

// The index's gait11: its DIR1 and GAI1 runs give back every frame's code, as computed
// from the poses; an index without GAI1 (written before it) says to rebuild.
TEST(GaitFeatures, TheIndexKeepsThemAndOldIndexesSayToRebuild) {
    const sim::Session s = gait_session(5);
    const IndexedMotion indexed = indexed_motion(s.motion, "gait");
    const Poses& poses = indexed.poses;
    const BodyUnits& units = indexed.units;
    const MotionFeatures& m = indexed.features;
    // Without gait12's STP1 and gestures22's SWG1 (written after GAI1): GAI1 last.
    Index built = build_index({m});
    built.has_steps = built.has_swings = false;
    built.steps.clear();
    built.swings.clear();
    const Index index = decode_index("gait.kdx", encode_index(built));
    ASSERT_TRUE(index.has_gait);
    const std::vector<PatternCode> eleven = pattern_codes(PatternFeatures::gait11, poses, units);
    EXPECT_EQ(pattern_frames_of(index, 0, PatternFeatures::gait11), eleven);
    EXPECT_NE(std::count_if(eleven.begin(), eleven.end(), [](PatternCode c) { return c >> 8 != 0; }), 0)
        << "the session has gait features on";
    EXPECT_EQ(pattern_frames_of(index, 0, PatternFeatures::gestures20),
              pattern_codes(PatternFeatures::gestures20, poses, units));
    Index old = built;
    old.has_gait = false;
    old.gait.clear();
    // The file without GAI1 is the file with it less that section (the last) and the header's count.
    const std::string bytes = encode_index(built), old_bytes = encode_index(old);
    EXPECT_EQ(bytes.size(), old_bytes.size() + gait_section_bytes(built));
    EXPECT_EQ(bytes.substr(20, old_bytes.size() - 20), old_bytes.substr(20));
    const Index read_old = decode_index("old.kdx", old_bytes);
    EXPECT_FALSE(read_old.has_gait);
    EXPECT_NO_THROW(pattern_frames_of(read_old, 0, PatternFeatures::gestures20));
    EXPECT_THROW(pattern_frames_of(read_old, 0, PatternFeatures::gait11), std::invalid_argument);
}

}  // namespace
}  // namespace kinedex::test
