// Each feature on constructed poses whose answer is worked out by hand (T-pose of
// test_support: hl = 0.28, sw = 0.4, hw = 0.2, fl = 0.43, cl = 0.2).
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "kinedex/core/runtime/detail/lane_geometry.hpp"
#include "kinedex/core/runtime/detail/relational.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

TEST(FeaturePoses, TPoseHasOnlyArmsSideways) {
    FrameCodes c = features_of(t_pose());
    EXPECT_EQ(c[0], 0) << "no lower-body feature in a T-pose";
    EXPECT_EQ(c[1], (1u << 4) | (1u << 5)) << "only rarm_sideways and larm_sideways";
    EXPECT_EQ(c[2], 0);
}

TEST(FeaturePoses, RightHandAboveHead) {
    Pose p = t_pose();
    p[relbow] = {-0.2f, 1.78f, 0};
    p[rwrist] = {-0.2f, 2.04f, 0};
    p[rfingers] = {-0.2f, 2.22f, 0};
    FrameCodes c = features_of(p);
    EXPECT_TRUE(bit(c, "rhand_raised"));
    EXPECT_FALSE(bit(c, "lhand_raised"));
    EXPECT_FALSE(bit(c, "rarm_sideways"));
    EXPECT_TRUE(bit(c, "larm_sideways"));
    EXPECT_FALSE(bit(c, "rhand_touch_head")) << "0.48 m from the head top, radius 0.28";
}

TEST(FeaturePoses, HandOnHead) {
    Pose p = t_pose();
    p[relbow] = {-0.4f, 1.6f, 0.1f};
    p[rwrist] = {-0.15f, 1.65f, 0.1f};
    p[rfingers] = {-0.05f, 1.7f, 0.05f};
    FrameCodes c = features_of(p);
    EXPECT_TRUE(bit(c, "rhand_touch_head"));
    EXPECT_FALSE(bit(c, "lhand_touch_head"));
}

TEST(FeaturePoses, SquatBendsBothKneesAndTheTorso) {
    Pose p = t_pose();
    const float drop = 0.45f;
    for (Joint j : {root, lhip, rhip, belly, chest, neck, head, headtop, lclavicle, rclavicle, lshoulder, rshoulder,
                    lelbow, relbow, lwrist, rwrist, lfingers, rfingers}) {
        p[j].y -= drop;
        p[j].z -= 0.05f;
    }
    p[lknee] = {0.1f, 0.52f, 0.4f};
    p[rknee] = {-0.1f, 0.52f, 0.4f};
    // Lean the upper body forward about the root.
    for (Joint j : {neck, head, headtop, lclavicle, rclavicle, lshoulder, rshoulder, lelbow, relbow, lwrist, rwrist,
                    lfingers, rfingers, chest, belly})
        p[j].z += 0.6f * (p[j].y - p[root].y);
    FrameCodes c = features_of(p);
    EXPECT_TRUE(bit(c, "rknee_bent"));
    EXPECT_TRUE(bit(c, "lknee_bent"));
    EXPECT_TRUE(bit(c, "torso_bent"));
}

TEST(FeaturePoses, OneFootRaisedHigh) {
    Pose p = t_pose();
    p[rknee] = {-0.1f, 0.95f, 0.43f};
    p[rankle] = {-0.1f, 0.8f, 0.85f};
    p[rtoes] = {-0.1f, 0.75f, 0.95f};
    FrameCodes c = features_of(p);
    EXPECT_TRUE(bit(c, "rfoot_raised"));
    EXPECT_FALSE(bit(c, "lfoot_raised"));
    EXPECT_TRUE(bit(c, "rfoot_front"));
    EXPECT_FALSE(bit(c, "lfoot_front"));
    EXPECT_FALSE(bit(c, "rknee_bent")) << "160 degrees at the knee";
}

TEST(FeaturePoses, FootRaisedOnlyAboveTheStrictThresholdFromRest) {
    // Toes 1.3 fl below the root: between on (1.2) and off (1.4). From rest (state 0) off.
    Pose p = t_pose();
    p[rtoes].y = 1.0f - 1.3f * 0.43f;
    EXPECT_FALSE(bit(features_of(p), "rfoot_raised"));
    // ...but on when the previous frame was above the strict threshold (hysteresis).
    FeatureTracker tr(body_units(t_pose().data()), 120.0);
    Pose high = p;
    high[rtoes].y = 1.0f - 1.1f * 0.43f;
    tr.step(high.data());
    FrameCodes c = tr.step(p.data());
    EXPECT_TRUE((c[0] >> 2) & 1);
    Pose low = p;
    low[rtoes].y = 1.0f - 1.5f * 0.43f;
    c = tr.step(low.data());
    EXPECT_FALSE((c[0] >> 2) & 1);
}

TEST(FeaturePoses, HandsTogether) {
    Pose p = t_pose();
    p[relbow] = {-0.25f, 1.25f, 0.2f};
    p[lelbow] = {0.25f, 1.25f, 0.2f};
    p[rwrist] = {-0.04f, 1.3f, 0.35f};
    p[lwrist] = {0.04f, 1.3f, 0.35f};
    p[rfingers] = {-0.04f, 1.4f, 0.45f};
    p[lfingers] = {0.04f, 1.4f, 0.45f};
    FrameCodes c = features_of(p);
    EXPECT_TRUE(bit(c, "hands_touching"));
    EXPECT_FALSE(bit(c, "arms_crossed"));
    EXPECT_TRUE(bit(c, "relbow_bent"));
    EXPECT_TRUE(bit(c, "lelbow_bent"));
    EXPECT_TRUE(bit(c, "rhand_front")) << "0.35 m ahead of the shoulder plane > 1.15 hl";
}

TEST(FeaturePoses, CrossedArms) {
    Pose p = t_pose();
    p[relbow] = {-0.25f, 1.25f, 0.2f};
    p[lelbow] = {0.25f, 1.25f, 0.2f};
    p[rwrist] = {0.15f, 1.3f, 0.25f};
    p[lwrist] = {-0.15f, 1.32f, 0.28f};
    p[rfingers] = {0.3f, 1.35f, 0.25f};
    p[lfingers] = {-0.3f, 1.37f, 0.28f};
    FrameCodes c = features_of(p);
    EXPECT_TRUE(bit(c, "arms_crossed"));
}

TEST(FeaturePoses, LegsCrossedAndSideways) {
    Pose p = t_pose();
    p[rankle] = {0.2f, 0.1f, 0.1f};
    p[rtoes] = {0.2f, 0.02f, 0.18f};
    EXPECT_TRUE(bit(features_of(p), "legs_crossed"));
    Pose q = t_pose();
    q[lknee] = {0.3f, 0.55f, 0};
    q[lankle] = {0.45f, 0.15f, 0};
    q[ltoes] = {0.45f, 0.07f, 0.08f};
    EXPECT_TRUE(bit(features_of(q), "lleg_sideways")) << "0.35 m out > 1.2 hw";
    EXPECT_FALSE(bit(features_of(q), "rleg_sideways"));
}

TEST(FeaturePoses, HandOnHipAndOnLeg) {
    Pose p = t_pose();
    p[lelbow] = {0.35f, 1.2f, -0.05f};
    p[lwrist] = {0.2f, 0.98f, 0.02f};
    p[lfingers] = {0.12f, 0.95f, 0.03f};
    FrameCodes c = features_of(p);
    EXPECT_TRUE(bit(c, "lhand_touch_hip"));
    EXPECT_FALSE(bit(c, "rhand_touch_hip"));
    Pose q = t_pose();
    q[rwrist] = {-0.12f, 0.35f, 0.05f};
    q[rfingers] = {-0.12f, 0.2f, 0.05f};
    EXPECT_TRUE(bit(features_of(q), "rhand_touch_leg"));
}

TEST(GenericFeatures, PlaneAngleMoveAndNmoveByHand) {
    using namespace relational;
    const Pose p = t_pose();
    // The plane (root, lshoulder, rshoulder) has its normal forward (+Z): 0.3 m in front.
    EXPECT_NEAR(plane_distance(p[root], p[lshoulder], p[rshoulder], Vec3{0, 1.2f, 0.3f}), 0.3f, 1e-6f);
    // nplane: along lhip -> rhip (-X), from rhip: the right ankle is 0 m out.
    EXPECT_NEAR(normal_plane_distance(p[lhip], p[rhip], p[rhip], p[rankle]), 0.0f, 1e-6f);
    EXPECT_NEAR(cos_angle(Vec3{1, 0, 0}, Vec3{0, 1, 0}), 0.0f, 1e-6f);
    EXPECT_TRUE(angle_at_most_obtuse(Vec3{1, 0, 0}, Vec3{-0.3f, 1, 0}, std::cos(110.0f * 3.14159265f / 180)));
    EXPECT_FALSE(angle_at_most_obtuse(Vec3{1, 0, 0}, Vec3{-1, 0.1f, 0}, std::cos(110.0f * 3.14159265f / 180)));
    // A hand moving forward at 2 m/s: F_nmove on the forward plane (neck, rhip, lhip) gives +2,
    // F_move along the hips' line (lhip -> rhip, -X) gives 0; moving right (-X) gives +1.5.
    const Vec3 v = trailing_velocity(Vec3{0, 0, 0.2f}, Vec3{0, 0, 0}, 12, 120.0f);
    EXPECT_NEAR(v.z, 2.0f, 1e-5f);
    EXPECT_NEAR(nmove_velocity(p[neck], p[rhip], p[lhip], v), 2.0f, 1e-5f);
    EXPECT_NEAR(move_velocity(p[lhip], p[rhip], v), 0.0f, 1e-6f);
    EXPECT_NEAR(move_velocity(p[lhip], p[rhip], Vec3{-1.5f, 0, 0}), 1.5f, 1e-6f);
    // Touch with and without the round caps.
    using lanes::of;
    EXPECT_TRUE(lanes::Capsule<float>(of({0, 0, 0}), of({0, 1, 0}), 0.2f, true, true).contains(of({0.1f, -0.1f, 0})));
    EXPECT_FALSE(lanes::Capsule<float>(of({0, 0, 0}), of({0, 1, 0}), 0.2f, false, true).contains(of({0.1f, -0.1f, 0})));
}

TEST(FeaturePoses, FastUsesTheTrailingWindow) {
    // A hand moving at 1.2 hl/s sideways: off (below the strict 1.25), then 1.5 hl/s: on.
    const BodyUnits u = body_units(t_pose().data());
    FeatureTracker tr(u, 120.0);
    Pose p = t_pose();
    FrameCodes c{};
    for (int f = 0; f < 30; ++f) {
        const float speed = (f < 15 ? 1.2f : 1.5f) * u.humerus_r;
        p[rfingers].x -= speed / 120.0f;
        c = tr.step(p.data());
        if (f == 14) {
            EXPECT_FALSE(bit(c, "rhand_fast"));
        }
    }
    EXPECT_TRUE(bit(c, "rhand_fast"));
    EXPECT_FALSE(bit(c, "lhand_fast"));
    EXPECT_EQ(velocity_window(120.0), 12);
    EXPECT_EQ(velocity_window(30.0), 3);
}

// The capsule test (bounding-sphere reject first, no division) against the distance it
// stands for, capsule_distance2 <= radius^2, for points inside, on and around capsules of
// any size and radius and either cap: equal except within rounding of the boundary.
RC_GTEST_PROP(Capsules, ContainsDecidesAsTheCapsuleDistance, ()) {
    auto coordinate = [] { return static_cast<float>(*rc::gen::inRange(-2000, 2001)) / 1000.0f; };
    const Vec3 a{coordinate(), coordinate(), coordinate()}, b{coordinate(), coordinate(), coordinate()};
    const float radius = static_cast<float>(*rc::gen::inRange(1, 40)) / 10.0f;
    const bool cap1 = *rc::gen::arbitrary<bool>(), cap2 = *rc::gen::arbitrary<bool>();
    using lanes::of;
    const lanes::Capsule<float> capsule(of(a), of(b), radius, cap1, cap2);
    for (int i = 0; i < 200; ++i) {
        // Half the points near the segment (where the boundary is), half anywhere.
        const float t = static_cast<float>(*rc::gen::inRange(-500, 1501)) / 1000.0f;
        const Vec3 near = a + (b - a) * t;
        const float spread = i % 2 ? 0.05f : 1.0f;
        const Vec3 q = near + Vec3{coordinate(), coordinate(), coordinate()} * spread;
        const float d2 = lanes::capsule_distance2(of(a), of(b), of(q), cap1, cap2);
        if (std::abs(d2 - radius * radius) > 1e-4f * radius * radius)
            RC_ASSERT((capsule.contains(of(q)) != 0) == (d2 <= radius * radius));
    }
}

}  // namespace
}  // namespace kinedex::test
