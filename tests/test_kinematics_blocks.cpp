// Forward kinematics in blocks of frames (offline) against one frame at a time (live):
// bit-identical joints, on sim motion and on the real clips; and the shared sine/cosine
// against double-precision std::sin/std::cos.
#include <cmath>
#include <cstring>

#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/sincos.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

TEST(SinCos, MatchesDoublePrecisionOverJointAngleRanges) {
    double worst = 0;
    float worst_at = 0;
    for (int i = -2'000'000; i <= 2'000'000; ++i) {
        const float x = static_cast<float>(i) * 5e-5f;  // [-100, 100] radians
        float s, c;
        sincos_float(x, s, c);
        const double e =
            std::max(std::abs(s - std::sin(static_cast<double>(x))), std::abs(c - std::cos(static_cast<double>(x))));
        if (e > worst) worst = e, worst_at = x;
    }
    EXPECT_LT(worst, 2.5e-7) << "at x = " << worst_at;
    float s, c;
    sincos_float(0.0f, s, c);
    EXPECT_EQ(s, 0.0f);
    EXPECT_EQ(c, 1.0f);
}

// Every frame of compute_poses (blocks of kFkLanes) equals FkPlan::run on that frame alone.
void expect_blocks_equal_single_frames(const Motion& m, const RigMap& rig) {
    const Poses poses = compute_poses(m, rig);
    const FkPlan plan(m.skeleton, rig, is_z_up(m, rig, UpAxis::automatic));
    FkPlan::Context context(plan);
    std::array<Vec3, kJointCount> one;
    int differ = 0;
    for (int f = 0; f < m.frames; ++f) {
        plan.run(m.frame_values(f), one, context);
        differ += std::memcmp(one.data(), poses.frame(f), sizeof one) != 0;
    }
    EXPECT_EQ(differ, 0) << m.path << ": " << differ << " of " << m.frames << " frames differ";
}

TEST(FkBlocks, EqualOneFrameAtATimeOnSimMotion) {
    // 1,001 frames: the last block is partial.
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 8, 5));
    s.motion.frames = std::min(s.motion.frames, 1001);
    s.motion.channels.resize(static_cast<std::size_t>(s.motion.frames) * s.motion.skeleton.channel_count);
    ASSERT_EQ(s.motion.frames % kFkLanes, 1001 % kFkLanes);
    expect_blocks_equal_single_frames(s.motion, map_rig(s.motion.skeleton, "sim"));
}

TEST(FkBlocks, EqualOneFrameAtATimeOnRealClips) {
    KINEDEX_REQUIRE_DATA();
    auto files = expand_motion_paths({data_dir() + "/hdm05", data_dir() + "/cmu"});
    ASSERT_FALSE(files.empty());
    for (std::size_t i = 0; i < files.size(); i += 10) {  // every tenth file: ASF/AMC and BVH
        const LoadedMotion lm = load_motion(files[i]);
        expect_blocks_equal_single_frames(lm.motion, lm.rig);
    }
}

}  // namespace
}  // namespace kinedex::test
