// The same motion translated, rotated about the vertical axis and scaled gives the same bits,
// up to float rounding: a transform rounds positions differently, so a quantity within
// rounding of its threshold may flip (about one frame in 5,000 here); a feature that is not
// invariant flips on a large share of the frames.
#include <cmath>

#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

struct Transform {
    float yaw_degrees, scale;
    Vec3 shift;
};

Poses transformed(const Poses& in, const Transform& t) {
    Poses out = in;
    const float c = std::cos(t.yaw_degrees * 3.14159265f / 180), s = std::sin(t.yaw_degrees * 3.14159265f / 180);
    for (Vec3& p : out.joints) {
        Vec3 r{c * p.x + s * p.z, p.y, -s * p.x + c * p.z};
        p = r * t.scale + t.shift;
    }
    return out;
}

BodyUnits scaled(BodyUnits u, float k) {
    for (float* f : {&u.humerus_l, &u.humerus_r, &u.shoulder_width, &u.hip_width, &u.femur_l, &u.femur_r,
                     &u.chest_length, &u.body_length})
        *f *= k;
    return u;
}

TEST(Invariance, TranslationRotationAndScaleKeepTheBitsUpToRounding) {
    sim::SessionSpec spec = sim::spec_for_duration(sim::all_actions(), 40, 11);
    sim::Session s = sim::make_session(spec);
    RigMap rig = map_rig(s.motion.skeleton, "sim");
    Poses poses = compute_poses(s.motion, rig, UpAxis::y);
    BodyUnits units = rest_body_units(s.motion.skeleton, rig);
    auto base = compute_features(poses, units);
    std::size_t on = 0;
    for (const auto& c : base) on += c[0] + c[1] + c[2] != 0;
    ASSERT_GT(on, base.size() / 2) << "the motion must exercise the features";
    for (Transform t : {Transform{90, 1, {0, 0, 0}}, Transform{37, 1, {1.5f, 0, -2.25f}},
                        Transform{0, 1.75f, {0, 0, 0}}, Transform{-123, 0.6f, {-3, 0.5f, 4}}}) {
        auto moved = compute_features(transformed(poses, t), scaled(units, t.scale));
        std::size_t differ = 0;
        for (std::size_t f = 0; f < base.size(); ++f) differ += base[f] != moved[f];
        EXPECT_LE(differ, base.size() / 1000) << "yaw " << t.yaw_degrees << " scale " << t.scale << ": " << differ
                                              << " of " << base.size() << " frames differ";
    }
}

TEST(Invariance, BodySizeUnitsComeFromTheSkeletonNotTheFirstFrame) {
    sim::SessionSpec spec;
    spec.actions = {sim::Action::squat};
    sim::Session s = sim::make_session(spec);
    RigMap rig = map_rig(s.motion.skeleton, "sim");
    BodyUnits a = rest_body_units(s.motion.skeleton, rig);
    Poses poses = compute_poses(s.motion, rig);
    // Rigid bones: the rest-pose humerus equals the humerus in any frame.
    const Vec3* mid = poses.frame(poses.frames / 2);
    EXPECT_NEAR(a.humerus_l, distance(mid[lshoulder], mid[lelbow]), 1e-4);
    EXPECT_NEAR(a.femur_r, distance(mid[rhip], mid[rknee]), 1e-4);
}

}  // namespace
}  // namespace kinedex::test
