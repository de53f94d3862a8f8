// The twenty features of the direction tracker (the directional51 set's twelve, and the
// gestures20 set's eight hand levels and motions beyond them) on constructed motion worked out
// by hand (the T-pose of test_support: hl = 0.28, +x its left, +z forward), each also turned
// about the vertical, moved and scaled (the features are relational: the same bits), on sim
// walks turning left and right, and the sets through the files, the index and the stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/index_frames.hpp"
#include "kinedex/core/offline/library_search.hpp"
#include "kinedex/core/offline/mirror.hpp"
#include "kinedex/core/offline/motion_setup.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/direction_features.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/ring_cursor.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/stream/frame_stage.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/stream_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Bit of a direction feature by name.
DirectionCode D(std::string_view name) {
    for (int d = 0; d < kTrackerFeatureCount; ++d)
        if (kDirectionFeatureNames[d] == name) return static_cast<DirectionCode>(1u << d);
    ADD_FAILURE() << "no direction feature " << name;
    return 0;
}

// Each frame's codes among `features` (by default the 51's twelve), the frames given by
// frame(f) (a pose) at fps, under a placement.
template <class Frame>
std::vector<DirectionCode> run(int frames, double fps, const Placement& at, Frame&& frame,
                               DirectionCode features = kDirectionTwelveMask) {
    BodyUnits units = body_units(at(t_pose()).data());
    DirectionFeatureTracker tracker(units, fps);
    std::vector<DirectionCode> out;
    for (int f = 0; f < frames; ++f) {
        const Pose p = at(frame(f));
        out.push_back(tracker.step(p.data()) & features);
    }
    return out;
}

// The T-pose turned about the vertical through its root by `radians`.
Pose turned(float radians) {
    return Placement{radians, 1, {}}(t_pose());
}

TEST(DirectionFeatures, TurningLeftAndRightAtSixtyDegreesASecond) {
    // 2 degrees a frame at 30 Hz is 60 degrees a second, at least 30 (on): the facing's
    // angle over the window (up to a second) grows with it, so the rate is 60 from the
    // second frame on. Positive yaw turns +z towards +x, the body's left.
    for (const Placement& at : kPlacements) {
        const auto left = run(60, 30, at, [](int f) { return turned(2.0f * f * kPi / 180); });
        const auto right = run(60, 30, at, [](int f) { return turned(-2.0f * f * kPi / 180); });
        EXPECT_EQ(left[0], 0) << "no turning in one frame";
        // Turned: 2f degrees since frame 0 (the window is two seconds), at least 45 from frame 23.
        for (int f = 1; f < 60; ++f) {
            EXPECT_EQ(left[f], D("turning_left") | (f >= 23 ? D("turned_left") : 0)) << f;
            EXPECT_EQ(right[f], D("turning_right") | (f >= 23 ? D("turned_right") : 0)) << f;
        }
    }
}

TEST(DirectionFeatures, TurningHasHysteresisInDegreesPerSecond) {
    // 25 degrees a second is between off (20) and on (30): not turning from rest, still
    // turning after a faster turn; 15 ends it.
    DirectionFeatureTracker tracker(body_units(t_pose().data()), 10.0);
    float yaw = 0;
    auto step = [&](float dps) {
        yaw += dps / 10 * kPi / 180;
        return tracker.step(turned(yaw).data()) & D("turning_left");
    };
    EXPECT_EQ(step(0), 0);
    for (int f = 0; f < 20; ++f) EXPECT_EQ(step(25), 0) << "25 degrees/s from rest";
    for (int f = 0; f < 10; ++f) step(50);  // a second at 50: the window's rate is 50
    EXPECT_NE(step(50), 0);
    // The window's mean falls from 50 towards 25 a frame at a time: on throughout.
    for (int f = 0; f < 20; ++f) EXPECT_NE(step(25), 0) << f;
    EXPECT_NEAR(tracker.values().turn_dps, 25, 0.01);
    for (int f = 0; f < 10; ++f) step(15);
    EXPECT_EQ(step(15), 0) << "15 degrees/s is below off";
}

// The trackers' ring cursor: the slot and the frames held stay within the ring however long
// the stream (no counter that grows with it), and back(k) is the slot k frames ago.
TEST(DirectionFeatures, TheRingCursorStaysInTheRingOnAnyLength) {
    RingCursor ring;
    ring.reset(5);
    for (int n = 0; n < 1000; ++n) {
        ASSERT_EQ(ring.slot(), n % 5) << n;
        ASSERT_EQ(ring.held(), std::min(n, 4)) << n;
        for (int k = 0; k <= ring.held(); ++k) {
            ASSERT_EQ(ring.back(k), (n - k) % 5) << n << " back " << k;
            ASSERT_TRUE(ring.back(k) >= 0 && ring.back(k) < 5);
        }
        ring.advance();
    }
    ring.reset(5);
    EXPECT_EQ(ring.slot(), 0);
    EXPECT_EQ(ring.held(), 0) << "reset starts afresh";
}

// At 1 kHz "turned" still covers two seconds (2000 frames, beyond the 1023 a fixed ring of
// 1024 held): 25 degrees a second (below turning's 30) is 45 degrees turned at 1.8 s and 50
// from 2 s on, through the ring's wrap (2500 frames); the offline pass gives the same codes.
TEST(DirectionFeatures, TurnedCoversTwoSecondsAtOneKilohertzLiveAndOffline) {
    constexpr double kFps = 1000;
    constexpr int kFrames = 2500;
    const BodyUnits units = body_units(t_pose().data());
    Poses poses;
    poses.fps = kFps;
    poses.frames = kFrames;
    poses.joints.resize(static_cast<std::size_t>(kFrames) * kJointCount);
    for (int f = 0; f < kFrames; ++f) {
        const Pose p = turned(25.0f * static_cast<float>(f) / 1000 * kPi / 180);
        std::copy(p.begin(), p.end(), poses.frame(f));
    }
    DirectionFeatureTracker tracker(units, kFps);
    std::vector<DirectionCode> live;
    for (int f = 0; f < kFrames; ++f) {
        live.push_back(tracker.step(poses.frame(f)));
        if (f == 1500) {
            EXPECT_NEAR(tracker.values().turned_deg, 37.5f, 0.05f);
        }
    }
    EXPECT_NEAR(tracker.values().turned_deg, 50.0f, 0.05f) << "two seconds at 25 degrees/s";
    for (int f = 0; f < kFrames; ++f) {
        if (f == 1800) continue;  // 45 exactly: on or off by rounding
        EXPECT_EQ(live[f] & kDirectionTwelveMask, f > 1800 ? D("turned_left") : 0) << f;
    }
    EXPECT_EQ(compute_direction_features(poses, units), live);
}

// The T-pose moved by `v` metres a second in its own frame (x its left, z forward) for
// frame f at fps.
Pose travelled(Vec3 v, int f, double fps) {
    Pose p = t_pose();
    const float t = static_cast<float>(f / fps);
    for (Vec3& j : p) j = j + v * t;
    return p;
}

TEST(DirectionFeatures, ForwardsBackwardsAndSidewaysInTheFacingFrame) {
    // 0.6 m/s is 2.14 hl/s, at least 1 (on); within 45 degrees of one direction.
    struct Case {
        Vec3 v;
        const char* feature;
    };
    const Case cases[] = {{{0, 0, 0.6f}, "moving_forward"},
                          {{0, 0, -0.6f}, "moving_backward"},
                          {{0.6f, 0, 0}, "moving_left"},
                          {{-0.6f, 0, 0}, "moving_right"},
                          // 30 degrees off forward towards the left: forward only.
                          {{0.3f, 0, 0.52f}, "moving_forward"}};
    for (const Placement& at : kPlacements)
        for (const Case& c : cases) {
            const auto codes = run(30, 30, at, [&](int f) { return travelled(c.v, f, 30); });
            EXPECT_EQ(codes[0], 0);
            for (int f = 1; f < 30; ++f) EXPECT_EQ(codes[f], D(c.feature)) << c.feature << " frame " << f;
        }
    // Standing still or walking slowly (0.2 m/s = 0.71 hl/s, below on): nothing.
    const auto slow = run(30, 30, {}, [&](int f) { return travelled({0, 0, 0.2f}, f, 30); });
    for (DirectionCode c : slow) EXPECT_EQ(c, 0);
}

TEST(DirectionFeatures, TheVelocityIsTheRootsInBodySizesPerSecond) {
    DirectionFeatureTracker tracker(body_units(t_pose().data()), 30.0);
    for (int f = 0; f < 20; ++f) tracker.step(travelled({-0.28f, 0, 0.56f}, f, 30).data());
    EXPECT_NEAR(tracker.values().forward, 2.0f, 1e-4);    // 0.56 m/s over hl = 0.28
    EXPECT_NEAR(tracker.values().leftward, -1.0f, 1e-4);  // to its right
    // 27 degrees off forward: forward only, though the sideways part reaches on (1 hl/s).
    EXPECT_EQ(tracker.step(travelled({-0.28f, 0, 0.56f}, 20, 30).data()) & kDirectionTwelveMask, D("moving_forward"));
}

TEST(DirectionFeatures, HandsAboveTheHeadOneOrBoth) {
    // The head top at 1.78: a wrist 0.1 above it is 0.36 hl above (>= 0, on); 0.05 below
    // (-0.18 hl) is between off (-0.25) and on: not from rest.
    auto raised = [](float right, float left) {
        Pose p = t_pose();
        p[relbow] = {-0.22f, 1.7f, 0}, p[rwrist] = {-0.2f, 1.78f + right, 0}, p[rfingers] = {-0.2f, 1.9f + right, 0};
        p[lelbow] = {0.22f, 1.7f, 0}, p[lwrist] = {0.2f, 1.78f + left, 0}, p[lfingers] = {0.2f, 1.9f + left, 0};
        return p;
    };
    for (const Placement& at : kPlacements) {
        EXPECT_EQ(run(1, 30, at, [&](int) { return raised(0.1f, -0.6f); })[0], D("rhand_above_head"));
        EXPECT_EQ(run(1, 30, at, [&](int) { return raised(-0.6f, 0.1f); })[0], D("lhand_above_head"));
        EXPECT_EQ(run(1, 30, at, [&](int) { return raised(0.1f, 0.1f); })[0],
                  D("rhand_above_head") | D("lhand_above_head"));
        EXPECT_EQ(run(1, 30, at, [&](int) { return raised(-0.05f, -0.05f); })[0], 0);
        // Raised, then lowered to 0.05 below: still above (off at -0.25 hl = -0.07).
        const auto lowered = run(2, 30, at, [&](int f) { return raised(f == 0 ? 0.1f : -0.05f, -0.6f); });
        EXPECT_EQ(lowered[1], D("rhand_above_head"));
    }
    EXPECT_EQ(run(1, 30, {}, [](int) { return t_pose(); })[0], 0) << "the T-pose: hands at shoulder height";
}

// The right wrist going sideways (along the shoulders) at `speed` m/s relative to the
// body, reversing every `leg` frames (never, for leg 0); the body itself moving sideways
// at `body` m/s. At 120 Hz.
Pose waving(int f, float speed, int leg, float body = 0) {
    Pose p = t_pose();
    p[relbow] = {-0.3f, 1.55f, 0.1f};
    const int in_leg = leg > 0 ? f % leg : f, legs = leg > 0 ? f / leg : 0;
    const float along = (legs % 2 == 0 ? static_cast<float>(in_leg) : static_cast<float>(leg - in_leg)) * speed / 120;
    p[rwrist] = {-0.3f - along, 1.7f, 0.1f};  // 0.08 below the head top: not above it
    p[rfingers] = {-0.3f - along, 1.85f, 0.1f};
    for (Vec3& j : p) j.x += body * static_cast<float>(f) / 120;
    return p;
}

TEST(DirectionFeatures, WavingIsBackAndForthSidewaysRelativeToTheBody) {
    // 0.6 m/s reversing every 0.2 s (24 frames): over the 0.8 s window (96 frames) the
    // sideways path is 0.48 m and, on whole legs, the net 0: 0.6 m/s = 2.14 hl/s (>= 1,
    // on); anywhere else the net is at most a leg (0.12 m): >= 1.6 hl/s, on.
    for (const Placement& at : kPlacements) {
        const auto wave = run(200, 120, at, [](int f) { return waving(f, 0.6f, 24); });
        for (int f = 96; f < 200; ++f) EXPECT_EQ(wave[f], D("rhand_waving")) << f;
        // The same speed one way only (a hand raised sideways) goes nowhere back: not waving.
        const auto sweep = run(96, 120, at, [](int f) { return waving(f, 0.6f, 0); });
        for (DirectionCode c : sweep) EXPECT_EQ(c & D("rhand_waving"), 0);
        // A body walking sideways with a still hand: moving, not waving.
        const auto walk = run(96, 120, at, [](int f) { return waving(f, 0, 0, 0.6f); });
        EXPECT_EQ(walk[95], D("moving_left"));
    }
    DirectionFeatureTracker tracker(body_units(t_pose().data()), 120.0);
    for (int f = 0; f <= 96; ++f) tracker.step(waving(f, 0.6f, 24).data());
    EXPECT_NEAR(tracker.values().rhand_waving, 0.6f / 0.28f, 1e-3) << "frame 96: four whole legs";
    EXPECT_NEAR(tracker.values().lhand_waving, 0, 1e-6);
}

TEST(DirectionFeatures, MirrorExchangesLeftAndRight) {
    EXPECT_EQ(mirror_code(PatternFeatures::directional51, PatternCode{1} << (kTemplateFeatureCount + 0)),
              PatternCode{1} << (kTemplateFeatureCount + 1))
        << "turning_left becomes turning_right";
    EXPECT_EQ(mirror_code(PatternFeatures::directional51, PatternCode{1} << (kTemplateFeatureCount + 4)),
              PatternCode{1} << (kTemplateFeatureCount + 4))
        << "moving_forward stays";
    EXPECT_EQ(mirror_code(PatternFeatures::directional51, PatternCode{1} << 2), PatternCode{1} << 3)
        << "the 39's permutation within the 51";
    for (int d = 0; d < kDirectionFeatureCount; ++d) EXPECT_EQ(kDirectionMirror[kDirectionMirror[d]], d);
    // Mirrored motion: the T-pose turning left, mirrored (x negated, sides exchanged), turns right.
    const auto left = run(10, 30, {}, [](int f) { return turned(2.0f * f * kPi / 180); });
    const auto mirrored_left = run(10, 30, {}, [](int f) {
        Pose p = turned(2.0f * f * kPi / 180);
        for (Vec3& j : p) j.x = -j.x;
        for (auto [l, r] : {std::pair{lhip, rhip},
                            {lshoulder, rshoulder},
                            {lwrist, rwrist},
                            {lelbow, relbow},
                            {lknee, rknee},
                            {lankle, rankle},
                            {ltoes, rtoes},
                            {lfingers, rfingers}})
            std::swap(p[l], p[r]);
        return p;
    });
    for (int f = 1; f < 10; ++f) {
        EXPECT_EQ(left[f], D("turning_left"));
        EXPECT_EQ(mirrored_left[f], D("turning_right"));
    }
}

TEST(DirectionFeatures, TheSetByNameRegionsAndFeatureNames) {
    EXPECT_EQ(parse_pattern_features("directional51"), PatternFeatures::directional51);
    EXPECT_EQ(feature_set_name(PatternFeatures::directional51), "directional51");
    EXPECT_EQ(feature_count(PatternFeatures::directional51), 51);
    EXPECT_EQ(pattern_feature_name(PatternFeatures::directional51, 2), "rhand_above_neck");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::directional51, 39), "turning_left");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::directional51, 41), "turned_left");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::directional51, 50), "lhand_waving");
    PatternCode all = 0;
    for (int r = 0; r < kSetCount; ++r) {
        const PatternCode m = region_mask(PatternFeatures::directional51, static_cast<FeatureSet>(r));
        EXPECT_EQ(m & all, 0u) << "regions are disjoint";
        all |= m;
        EXPECT_EQ(m & ((PatternCode{1} << 39) - 1),
                  region_mask(PatternFeatures::templates39, static_cast<FeatureSet>(r)));
    }
    EXPECT_EQ(all, (PatternCode{1} << 51) - 1);
    EXPECT_NE(region_mask(PatternFeatures::directional51, FeatureSet::mixed) & (PatternCode{1} << 39), 0u)
        << "turning is the whole body's";
    EXPECT_NE(region_mask(PatternFeatures::directional51, FeatureSet::upper) & (PatternCode{1} << 47), 0u)
        << "a hand above the head is the upper body's";
}

// A sim session of walks turning left and right and straight, for performer `seed`. The
// sim turns its performer at once at the start of each idle: idles of 2.1 s at least let
// that turn leave the two-second window before the next action.
sim::Session turning_session(std::uint64_t seed) {
    sim::SessionSpec spec;
    spec.seed = seed;
    spec.idle_between = 3.0;
    for (int i = 0; i < 2; ++i)
        for (sim::Action a : {sim::Action::walk_turn_left, sim::Action::walk, sim::Action::walk_turn_right,
                              sim::Action::wave, sim::Action::arms_raised})
            spec.actions.push_back(a);
    return sim::make_session(spec);
}

TEST(DirectionFeatures, SimWalksTurningLeftAndRight) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const sim::Session s = turning_session(seed);
        RigMap rig = map_rig(s.motion.skeleton, "sim");
        const auto codes =
            compute_direction_features(compute_poses(s.motion, rig), rest_body_units(s.motion.skeleton, rig));
        for (const sim::Label& l : s.labels) {
            int left = 0, right = 0, forward = 0, waving = 0;
            for (int f = l.start; f < l.end; ++f) {
                left += (codes[f] & (D("turning_left") | D("turned_left"))) != 0;
                right += (codes[f] & (D("turning_right") | D("turned_right"))) != 0;
                forward += (codes[f] & D("moving_forward")) != 0;
                waving += (codes[f] & D("rhand_waving")) != 0;
            }
            const int n = l.end - l.start;
            const std::string what = std::string(sim::action_name(l.action)) + " seed " + std::to_string(seed);
            switch (l.action) {
                case sim::Action::walk_turn_left:
                    EXPECT_GE(left, n / 3) << what;
                    EXPECT_EQ(right, 0) << what;
                    EXPECT_GE(forward, n / 2) << what;
                    break;
                case sim::Action::walk_turn_right:
                    EXPECT_GE(right, n / 3) << what;
                    EXPECT_EQ(left, 0) << what;
                    EXPECT_GE(forward, n / 2) << what;
                    break;
                case sim::Action::walk:
                    EXPECT_EQ(left + right, 0) << what;
                    EXPECT_GE(forward, n / 2) << what;
                    break;
                case sim::Action::wave:
                    EXPECT_GE(waving, n / 3) << what;
                    break;
                default:
                    EXPECT_EQ(left + right + forward, 0) << what;
            }
        }
    }
}

// Patterns in the 51 learned on performers 1-3's turning walks (the other actions as
// negatives): on performer 4 the live stream fires exactly what search finds, the left
// pattern on left turns only, the right on right turns only.
TEST(DirectionFeatures, LearnedTurnsFireLiveAsOfflineAndOnTheirSideOnly) {
    const sim::Action turns[2] = {sim::Action::walk_turn_left, sim::Action::walk_turn_right};
    const std::vector<sim::Session> sessions = {turning_session(1), turning_session(2), turning_session(3)};
    const std::vector<Pattern> ps = {learn_sim_action("left", sessions, turns[0], PatternFeatures::directional51),
                                     learn_sim_action("right", sessions, turns[1], PatternFeatures::directional51)};
    const sim::Session held = turning_session(4);
    const std::vector<Fire> offline = offline_fires(ps, held.motion);
    EXPECT_EQ(replay_fires(ps, held.motion), offline);
    int on_side = 0;
    for (const auto& [pattern, frame] : offline) {
        const auto label = label_of_fire(held, frame);
        ASSERT_NE(label, held.labels.end()) << "a fire outside any action, frame " << frame;
        EXPECT_EQ(label->action, turns[pattern]) << ps[pattern].name << " at frame " << frame;
        on_side += label->action == turns[pattern];
    }
    EXPECT_GE(on_side, 3) << "of the four turns";
}

// The per-frame stage with patterns in the 51, the 20, gait11, gait12 or gestures22 (so it
// runs the direction tracker)
// allocates nothing once set up, and fires what search finds.
class DirectionSets : public ::testing::TestWithParam<PatternFeatures> {};
INSTANTIATE_TEST_SUITE_P(DirectionFeatures, DirectionSets,
                         ::testing::Values(PatternFeatures::directional51, PatternFeatures::gestures20,
                                           PatternFeatures::gait11, PatternFeatures::gait12,
                                           PatternFeatures::gestures22));

TEST_P(DirectionSets, TheLiveStageAllocatesNothingPerFrame) {
    std::vector<std::vector<PatternCode>> ex, neg;
    const sim::Session s = turning_session(1);
    const auto codes = offline_codes(s.motion, GetParam());
    for (const sim::Label& l : s.labels)
        (l.action == sim::Action::walk_turn_left ? ex : neg)
            .push_back(decimate(std::span(codes).subspan(l.start, l.end - l.start), 4));
    const std::vector<Pattern> ps = {learn_pattern("left", ex, neg, in_set(GetParam()))};
    const sim::Session held = turning_session(2);
    stream::FrameStage stage(ps);
    stage.setup(setup_for(held.motion));
    const stream::StreamKinematics& fk = stage.kinematics();
    stream::StreamKinematics::Context context = fk.make_context();
    std::vector<stream::QueuedFrame> frame(1);
    std::vector<Fire> fired;
    fired.reserve(1000);  // the test's own record, before the measured frames
    std::uint64_t before = 0;
    for (int f = 0; f < held.motion.frames; ++f) {
        if (f == 100) before = allocations();
        stream::PoseFrame& pose = frame[0].emplace<stream::PoseFrame>();
        pose.index = f;
        fk.run(held.motion.frame(f), pose.joints, context);
        stage.process(frame, [&](const stream::MatchEvent& e) {
            if (const auto* t = std::get_if<stream::TemplateFired>(&e)) fired.emplace_back(0, t->frame);
        });
    }
    EXPECT_EQ(allocations() - before, 0u) << "heap allocations per frame";
    EXPECT_EQ(fired, offline_fires(ps, held.motion));
    EXPECT_FALSE(fired.empty());
}

TEST(DirectionFeatures, TheIndexKeepsThemAndOldIndexesSayToRebuild) {
    const sim::Session s = turning_session(5);
    const IndexedMotion indexed = indexed_motion(s.motion, "turns");
    const Poses& poses = indexed.poses;
    const BodyUnits& units = indexed.units;
    MotionFeatures m = indexed.features;
    const Index index = decode_index("turns.kdx", encode_index(build_index({m})));
    ASSERT_TRUE(index.has_directions);
    EXPECT_EQ(pattern_frames_of(index, 0, PatternFeatures::directional51),
              pattern_codes(PatternFeatures::directional51, poses, units));
    EXPECT_EQ(pattern_frames_of(index, 0, PatternFeatures::templates39),
              pattern_codes(PatternFeatures::templates39, poses, units));
    // Built without them (as before the set): the 39 still answer, the 51 say to rebuild.
    m.directions.clear();
    const Index old = decode_index("old.kdx", encode_index(build_index({m})));
    EXPECT_FALSE(old.has_directions);
    EXPECT_NO_THROW(pattern_frames_of(old, 0, PatternFeatures::templates39));
    EXPECT_THROW(pattern_frames_of(old, 0, PatternFeatures::directional51), std::invalid_argument);
}

TEST(DirectionFeatures, APatternFileInTheSetRoundTrips) {
    std::vector<std::vector<PatternCode>> ex = {{PatternCode{1} << 39 | 1, PatternCode{1} << 47},
                                                {PatternCode{1} << 39 | 1, PatternCode{1} << 47}};
    const Pattern p = learn_pattern("turn", ex, {}, in_set(PatternFeatures::directional51));
    const std::string json = pattern_to_json(p);
    EXPECT_NE(json.find("\"feature_set\": \"directional51\""), std::string::npos) << json;
    const Pattern back = pattern_from_json("turn.json", json);
    ASSERT_TRUE(back.motion_template());
    EXPECT_EQ(back.motion_template()->features, PatternFeatures::directional51);
    EXPECT_EQ(back.motion_template()->quantized, p.motion_template()->quantized);
    EXPECT_EQ(back.motion_template()->quantized[0][39], 1) << "turning_left required in the first column";
}

// The right arm in the T-pose's shoulder plane with the elbow and the wrist at given heights
// (the shoulders at 1.5), the left arm hanging; and the same for the left arm.
Pose arm_at(float elbow_y, float wrist_y, bool left = false) {
    Pose p = t_pose();
    p[relbow] = {-0.25f, 1.22f, 0}, p[rwrist] = {-0.25f, 0.98f, 0}, p[rfingers] = {-0.25f, 0.9f, 0};
    p[lelbow] = {0.25f, 1.22f, 0}, p[lwrist] = {0.25f, 0.98f, 0}, p[lfingers] = {0.25f, 0.9f, 0};
    const float x = left ? 0.3f : -0.3f;
    p[left ? lelbow : relbow] = {x, elbow_y, 0.05f};
    p[left ? lwrist : rwrist] = {x, wrist_y, 0.15f};
    p[left ? lfingers : rfingers] = {x, wrist_y + 0.08f, 0.15f};
    return p;
}

TEST(GestureFeatures, HandAboveTheElbowAndAboveTheShoulderInHumerusLengths) {
    // hl = 0.28: above the elbow on at 0.07 m (0.25 hl), off at 0.028 (0.1 hl); above the
    // shoulder on at 0, off 0.056 below it (-0.2 hl).
    const DirectionCode levels =
        D("rhand_above_elbow") | D("lhand_above_elbow") | D("rhand_above_shoulder") | D("lhand_above_shoulder");
    for (const Placement& at : kPlacements)
        for (bool left : {false, true}) {
            const DirectionCode elbow = left ? D("lhand_above_elbow") : D("rhand_above_elbow");
            const DirectionCode shoulder = left ? D("lhand_above_shoulder") : D("rhand_above_shoulder");
            const auto pose = [&](float e, float w) { return [=](int) { return arm_at(e, w, left); }; };
            EXPECT_EQ(run(1, 30, at, pose(1.22f, 0.98f), levels)[0], 0) << "hanging";
            // A forearm raised in front of the chest (0.1 above the elbow, 0.15 below the shoulder).
            EXPECT_EQ(run(1, 30, at, pose(1.25f, 1.35f), levels)[0], elbow);
            EXPECT_EQ(run(1, 30, at, pose(1.25f, 1.3f), levels)[0], 0) << "0.05 above the elbow: below on";
            EXPECT_EQ(run(1, 30, at, pose(1.35f, 1.55f), levels)[0], elbow | shoulder) << "above the shoulder";
            // Hysteresis: lowered to 0.03 below the shoulder and 0.04 above the elbow, both stay
            // on after a raise, and neither comes on from rest.
            const auto lowered = run(
                2, 30, at, [&](int f) { return f == 0 ? arm_at(1.35f, 1.55f, left) : arm_at(1.43f, 1.47f, left); },
                levels);
            EXPECT_EQ(lowered[1], elbow | shoulder);
            EXPECT_EQ(run(1, 30, at, pose(1.43f, 1.47f), levels)[0], 0);
        }
}

TEST(GestureFeatures, RisingAndLoweringAreTheWristsRelativeToTheNeck) {
    // The right wrist rising at 0.4 m/s (1.43 hl/s, at least 0.8: on) from hanging; the
    // same lowering; at 0.1 m/s (0.36 hl/s) neither; the whole body rising (a jump) neither.
    const DirectionCode motions = D("rhand_rising") | D("lhand_rising") | D("rhand_lowering") | D("lhand_lowering");
    const auto moving = [](float wrist_speed, float body_speed) {
        return [=](int f) {
            Pose p = arm_at(1.22f, 0.7f + wrist_speed * static_cast<float>(f) / 30);
            for (Vec3& j : p) j.y += body_speed * static_cast<float>(f) / 30;
            return p;
        };
    };
    for (const Placement& at : kPlacements) {
        const auto up = run(20, 30, at, moving(0.4f, 0), motions);
        const auto down = run(20, 30, at, moving(-0.4f, 0), motions);
        const auto slow = run(20, 30, at, moving(0.1f, 0), motions);
        const auto jump = run(20, 30, at, moving(0, 0.8f), motions);
        EXPECT_EQ(up[0], 0) << "no motion in one frame";
        for (int f = 1; f < 20; ++f) {
            EXPECT_EQ(up[f], D("rhand_rising")) << f;
            EXPECT_EQ(down[f], D("rhand_lowering")) << f;
            EXPECT_EQ(slow[f], 0) << f;
            EXPECT_EQ(jump[f], 0) << f;
        }
    }
    DirectionFeatureTracker tracker(body_units(t_pose().data()), 30.0);
    for (int f = 0; f < 20; ++f) tracker.step(moving(0.4f, 0.8f)(f).data());
    EXPECT_NEAR(tracker.values().rhand_rise, 0.4f / 0.28f, 1e-3) << "the body's own rise taken out";
    EXPECT_NEAR(tracker.values().lhand_rise, 0, 1e-4);
}

TEST(GestureFeatures, TheSetByNameRegionsMirrorAndFrameCode) {
    EXPECT_EQ(parse_pattern_features("gestures20"), PatternFeatures::gestures20);
    EXPECT_EQ(feature_set_name(PatternFeatures::gestures20), "gestures20");
    EXPECT_EQ(feature_count(PatternFeatures::gestures20), 20);
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gestures20, 0), "turning_left");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gestures20, 12), "rhand_above_elbow");
    EXPECT_EQ(pattern_feature_name(PatternFeatures::gestures20, 19), "lhand_lowering");
    PatternCode all = 0;
    for (int r = 0; r < kSetCount; ++r) {
        const PatternCode m = region_mask(PatternFeatures::gestures20, static_cast<FeatureSet>(r));
        EXPECT_NE(m, 0u) << "every region has features";
        EXPECT_EQ(m & all, 0u) << "regions are disjoint";
        all |= m;
    }
    EXPECT_EQ(all, (PatternCode{1} << 20) - 1);
    EXPECT_EQ(region_mask(PatternFeatures::gestures20, FeatureSet::upper) & D("lhand_rising"), D("lhand_rising"));
    EXPECT_EQ(region_mask(PatternFeatures::gestures20, FeatureSet::lower) & D("moving_forward"), D("moving_forward"));
    EXPECT_EQ(mirror_code(PatternFeatures::gestures20, D("rhand_above_shoulder") | D("turning_left")),
              D("lhand_above_shoulder") | D("turning_right"));
    EXPECT_EQ(mirror_code(PatternFeatures::gestures20, D("lhand_lowering") | D("moving_forward")),
              D("rhand_lowering") | D("moving_forward"));
    for (int d = 0; d < kGestureFeatureCount; ++d) EXPECT_EQ(kDirectionMirror[kDirectionMirror[d]], d);
    // The per-frame code: all twenty for the 20, the first twelve after the 39 for the 51.
    const PatternFrame frame{0, 5, D("rhand_rising") | D("turning_left")};
    EXPECT_EQ(frame.code(PatternFeatures::gestures20), D("rhand_rising") | D("turning_left"));
    EXPECT_EQ(frame.code(PatternFeatures::directional51), 5 | PatternCode{1} << kTemplateFeatureCount);
}

// Sim's raise of both arms and its wave (the right hand) by the hand levels and motions;
// its walks keep both hands below the elbow.
TEST(GestureFeatures, SimRaisesAndWavesByTheHandLevels) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const sim::Session s = turning_session(seed);
        RigMap rig = map_rig(s.motion.skeleton, "sim");
        const auto codes =
            compute_direction_features(compute_poses(s.motion, rig), rest_body_units(s.motion.skeleton, rig));
        for (const sim::Label& l : s.labels) {
            int above_shoulder[2] = {}, above_elbow[2] = {}, rising[2] = {}, lowering[2] = {};
            for (int f = l.start; f < l.end; ++f)
                for (int h = 0; h < 2; ++h) {
                    const char* side = h == 0 ? "r" : "l";
                    const auto on = [&](const char* what) {
                        return (codes[f] & D(std::string(side) + "hand_" + what)) != 0;
                    };
                    above_shoulder[h] += on("above_shoulder"), above_elbow[h] += on("above_elbow");
                    rising[h] += on("rising"), lowering[h] += on("lowering");
                }
            const int n = l.end - l.start;
            const std::string what = std::string(sim::action_name(l.action)) + " seed " + std::to_string(seed);
            switch (l.action) {
                case sim::Action::arms_raised:
                    for (int h = 0; h < 2; ++h) {
                        EXPECT_GE(above_shoulder[h], n / 2) << what;
                        EXPECT_GE(above_elbow[h], n / 2) << what;
                        EXPECT_GE(rising[h], 20) << what << ": the raise";
                        EXPECT_GE(lowering[h], 10) << what << ": the lowering";
                    }
                    break;
                case sim::Action::wave:  // the right hand
                    EXPECT_GE(above_shoulder[0], n / 2) << what;
                    EXPECT_EQ(above_shoulder[1] + above_elbow[1], 0) << what << ": the left hand stays down";
                    break;
                case sim::Action::walk:
                case sim::Action::walk_turn_left:
                case sim::Action::walk_turn_right:
                    EXPECT_EQ(above_shoulder[0] + above_shoulder[1] + above_elbow[0] + above_elbow[1], 0) << what;
                    break;
                default:
                    break;
            }
        }
    }
}

// Patterns in the 20 learned on performers 1-3 (a raise of both arms, a wave, a left turn;
// the other actions as negatives): on performer 4 the live stream fires exactly what search
// finds, bit for bit the same codes offline and live.
TEST(GestureFeatures, LearnedGesturesFireLiveAsOffline) {
    const sim::Action actions[3] = {sim::Action::arms_raised, sim::Action::wave, sim::Action::walk_turn_left};
    const std::vector<sim::Session> sessions = {turning_session(1), turning_session(2), turning_session(3)};
    std::vector<Pattern> ps;
    for (const sim::Action a : actions)
        ps.push_back(learn_sim_action(std::string(sim::action_name(a)), sessions, a, PatternFeatures::gestures20));
    const sim::Session held = turning_session(4);
    const std::vector<Fire> offline = offline_fires(ps, held.motion);
    EXPECT_EQ(replay_fires(ps, held.motion), offline);
    int right = 0;
    for (const auto& [pattern, frame] : offline) {
        const auto label = label_of_fire(held, frame);
        right += label != held.labels.end() && label->action == actions[pattern];
    }
    EXPECT_GE(right, 4) << "of the six actions";
}

// The index's twenty: its DIR1 and HND1 runs give back every frame's gestures20 code, as
// the motion's own features; the other sections are bit for bit those of an index without
// HND1 (as written before it), which still answers the 51 and says to rebuild for the 20.
TEST(GestureFeatures, TheIndexKeepsTheHandFeaturesBesideTheTwelve) {
    const sim::Session s = turning_session(5);
    const IndexedMotion indexed = indexed_motion(s.motion, "turns");
    const Poses& poses = indexed.poses;
    const BodyUnits& units = indexed.units;
    const MotionFeatures& m = indexed.features;
    // Without gait11's GAI1, gait12's STP1 and gestures22's SWG1 (written after HND1): the
    // file as h-index wrote it, HND1 last.
    Index built = build_index({m});
    built.has_gait = built.has_steps = built.has_swings = false;
    built.gait.clear();
    built.steps.clear();
    built.swings.clear();
    const std::string bytes = encode_index(built);
    const Index index = decode_index("turns.kdx", bytes);
    ASSERT_TRUE(index.has_hands);
    const std::vector<PatternCode> twenty = pattern_codes(PatternFeatures::gestures20, poses, units);
    ASSERT_EQ(pattern_frames_of(index, 0, PatternFeatures::gestures20), twenty);
    EXPECT_TRUE(std::any_of(twenty.begin(), twenty.end(), [](PatternCode c) { return c >> kDirectionFeatureCount; }))
        << "some hand feature on";
    EXPECT_EQ(pattern_frames_of(index, 0, PatternFeatures::directional51),
              pattern_codes(PatternFeatures::directional51, poses, units));
    // Without the section: the same bytes but for the header's count and the section itself.
    Index old = built;
    old.has_hands = false;
    old.hands.clear();
    const std::string old_bytes = encode_index(old);
    const std::size_t hands = hand_section_bytes(built);
    ASSERT_GT(hands, 0u);
    EXPECT_EQ(bytes.size(), old_bytes.size() + hands);
    EXPECT_EQ(bytes.substr(0, 12), old_bytes.substr(0, 12)) << "magic and version";
    EXPECT_EQ(bytes.substr(20, old_bytes.size() - 20), old_bytes.substr(20));
    const Index read_old = decode_index("old.kdx", old_bytes);
    EXPECT_FALSE(read_old.has_hands);
    EXPECT_EQ(pattern_frames_of(read_old, 0, PatternFeatures::directional51),
              pattern_codes(PatternFeatures::directional51, poses, units));
    try {
        pattern_frames_of(read_old, 0, PatternFeatures::gestures20);
        ADD_FAILURE() << "an index without the hand features answered the 20";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("rebuild it"), std::string::npos) << e.what();
    }
    // Appending to it keeps it without them; appending to the new one keeps them.
    Index grown = read_old;
    append_to_index(grown, {m});
    EXPECT_FALSE(grown.has_hands);
    Index grown_new = index;
    append_to_index(grown_new, {m});
    ASSERT_TRUE(grown_new.has_hands);
    EXPECT_EQ(pattern_frames_of(grown_new, 1, PatternFeatures::gestures20), twenty);
}

// Patterns in the 20 (and the same gestures in the 51) learned on performers 1-3, searched
// through an index of performers 4 and 5, hit exactly what a scan of their files' features
// hits, with keyframes and without.
TEST(GestureFeatures, SearchThroughTheIndexEqualsAScanOfTheFiles) {
    const sim::Action actions[3] = {sim::Action::arms_raised, sim::Action::wave, sim::Action::walk_turn_left};
    std::vector<Pattern> ps;
    for (PatternFeatures set : {PatternFeatures::gestures20, PatternFeatures::directional51}) {
        std::vector<std::vector<PatternCode>> ex[3], neg[3];
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            const sim::Session s = turning_session(seed);
            const auto codes = offline_codes(s.motion, set);
            for (const sim::Label& l : s.labels) {
                const auto cols = decimate(std::span(codes).subspan(l.start, l.end - l.start), 4);
                for (int a = 0; a < 3; ++a) (l.action == actions[a] ? ex[a] : neg[a]).push_back(cols);
            }
        }
        for (int a = 0; a < 3; ++a)
            ps.push_back(
                learn_pattern(std::string(sim::action_name(actions[a])) + "_" + std::string(feature_set_name(set)),
                              ex[a], neg[a], in_set(set)));
    }
    std::vector<MotionFeatures> motions;
    std::vector<std::pair<Poses, BodyUnits>> files;
    for (std::uint64_t seed : {4, 5}) {
        const sim::Session s = turning_session(seed);
        RigMap rig = map_rig(s.motion.skeleton, "sim");
        const Poses poses = compute_poses(s.motion, rig);
        const BodyUnits units = rest_body_units(s.motion.skeleton, rig);
        motions.push_back({{"turns" + std::to_string(seed), s.motion.frames, s.motion.fps},
                           compute_features(poses, units),
                           compute_template_features(poses, units),
                           {},
                           compute_direction_features(poses, units)});
        files.emplace_back(poses, units);
    }
    const Index index = decode_index("turns.kdx", encode_index(build_index(motions)));
    using Key = std::tuple<std::size_t, std::uint32_t, std::int64_t, std::int64_t>;
    for (TemplateGating gating : {TemplateGating::exhaustive, TemplateGating::keyframes}) {
        std::vector<Key> expected, got;
        for (const LibraryHit& h : search_library(index, ps, gating))
            got.emplace_back(h.pattern, h.motion, h.start, h.fire);
        for (std::uint32_t m = 0; m < files.size(); ++m)
            for (std::size_t p = 0; p < ps.size(); ++p) {
                const MotionTemplate& t = tmpl(ps[p]);
                const auto codes = pattern_codes(t.features, files[m].first, files[m].second);
                for (const PatternHit& h : search_pattern(t, codes, index.motions[m].fps, gating))
                    expected.emplace_back(p, m, h.start, h.fire);
            }
        std::sort(expected.begin(), expected.end());
        std::sort(got.begin(), got.end());
        EXPECT_EQ(got, expected);
        std::size_t in_twenty = 0;
        for (const Key& k : expected) in_twenty += tmpl(ps[std::get<0>(k)]).features == PatternFeatures::gestures20;
        EXPECT_GE(in_twenty, 4u) << "hits of the 20's patterns";
    }
}

}  // namespace
}  // namespace kinedex::test
