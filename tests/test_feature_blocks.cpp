// Features four frames at a time (one per vector lane: the offline pass, and the live
// stage when frames queue up) against one frame at a time: the same codes bit for bit, on
// random poses full of degenerate geometry (coincident joints, zero-length bones), in
// random mixes of blocks and single steps, on sim motion at several rates, and on every
// real clip.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

// The frames where compute_features and FeatureTracker::step differ.
int frames_differing(const Poses& poses, const BodyUnits& units) {
    const std::vector<FrameCodes> blocks = compute_features(poses, units);
    FeatureTracker tracker(units, poses.fps);
    int differ = 0;
    for (int f = 0; f < poses.frames; ++f)
        differ += tracker.step(poses.frame(f)) != blocks[static_cast<std::size_t>(f)];
    return differ;
}

// Joints on a coarse grid around a T-pose, so that joints often coincide, bones have zero
// length and points lie exactly on planes and capsule ends: every guarded division and
// every branch boundary of the tests is taken in some lane.
RC_GTEST_PROP(FeatureBlocks, EqualOneFrameAtATimeOnRandomPoses, ()) {
    const int frames = *rc::gen::inRange(1, 40);
    const double fps = *rc::gen::element(120.0, 30.0, 25.0, 10.0);
    const float step = *rc::gen::element(0.0f, 0.05f, 0.25f);
    Poses poses;
    poses.fps = fps;
    poses.frames = frames;
    const Pose base = t_pose();
    for (int f = 0; f < frames; ++f)
        for (std::size_t j = 0; j < kJointCount; ++j) {
            auto jitter = [&] { return static_cast<float>(*rc::gen::inRange(-4, 5)) * step; };
            const bool collapse = *rc::gen::inRange(0, 8) == 0;  // onto the root
            const Vec3 p = collapse ? base[root] : base[j] + Vec3{jitter(), jitter(), jitter()};
            poses.joints.push_back(p);
        }
    const BodyUnits units = body_units(base.data());
    RC_ASSERT(frames_differing(poses, units) == 0);
    // As the live stage takes them: blocks of whatever has arrived, 1 to 4 frames.
    FeatureTracker single(units, fps), mixed(units, fps);
    for (int f = 0; f < frames;) {
        const int count = std::min(*rc::gen::inRange(1, FeatureTracker::kBlock + 1), frames - f);
        const Vec3* block[FeatureTracker::kBlock];
        FrameCodes codes[FeatureTracker::kBlock];
        for (int l = 0; l < count; ++l) block[l] = poses.frame(f + l);
        mixed.step_block(block, count, codes);
        for (int l = 0; l < count; ++l) RC_ASSERT(single.step(block[l]) == codes[l]);
        f += count;
    }
}

TEST(FeatureBlocks, EqualOneFrameAtATimeOnSimMotion) {
    for (double fps : {120.0, 30.0}) {
        sim::SessionSpec spec = sim::spec_for_duration(sim::all_actions(), 12, 7);
        spec.fps = fps;
        const sim::Session s = sim::make_session(spec);
        const RigMap rig = map_rig(s.motion.skeleton, "sim");
        Poses poses = compute_poses(s.motion, rig);
        poses.frames -= poses.frames % 4 == 1 ? 0 : 1;  // a partial last block either way
        EXPECT_EQ(frames_differing(poses, rest_body_units(s.motion.skeleton, rig)), 0) << fps << " fps";
    }
}

TEST(FeatureBlocks, EqualOneFrameAtATimeOnEveryRealClip) {
    KINEDEX_REQUIRE_DATA();
    const auto files = expand_motion_paths({data_dir() + "/hdm05", data_dir() + "/cmu", data_dir() + "/bvh-zoo"});
    int checked = 0;
    for (const std::string& file : files) {
        LoadedMotion lm;
        try {
            lm = load_motion(file);
        } catch (const InputError&) {
            continue;  // the zoo's refused rigs (their outcome is tested elsewhere)
        }
        EXPECT_EQ(frames_differing(lm.poses, lm.units), 0) << file;
        ++checked;
    }
    EXPECT_GE(checked, 200);
}

}  // namespace
}  // namespace kinedex::test
