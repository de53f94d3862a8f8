// Checks that run: the per-frame stage's options and stream attributes refused at set-up
// with an Error naming what is wrong (as ozz's builders validate), and the preconditions
// (asserts) stopping the program in a build that compiles them in (KINEDEX_ASSERTS: the
// sanitizer and fuzz builds), a test that says so and skips in a build that does not.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "kinedex/core/offline/motion_setup.hpp"
#include "kinedex/core/runtime/error.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/stream/frame_stage.hpp"

namespace kinedex::test {
namespace {

std::string refusal(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

const std::vector<Pattern> kNoPatterns;

TEST(FrameStageOptions, EachOutOfRangeOptionIsRefusedByName) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    auto made = [](const stream::FrameStageOptions& o) {
        return refusal([&] { stream::FrameStage s(kNoPatterns, o); });
    };
    EXPECT_EQ(made({}), "");
    EXPECT_EQ(made({.continuous_hz = 30, .history_s = 4, .gating = TemplateGating::keyframes}), "");
    EXPECT_NE(made({.continuous_hz = -1}).find("continuous_hz -1"), std::string::npos);
    EXPECT_NE(made({.continuous_hz = nan}).find("continuous_hz"), std::string::npos);
    EXPECT_NE(made({.continuous_hz = stream::kMaxContinuousHz * 2}).find("continuous_hz"), std::string::npos);
    EXPECT_NE(made({.history_s = -0.5}).find("history_s -0.5"), std::string::npos);
    EXPECT_NE(made({.history_s = std::numeric_limits<double>::infinity()}).find("history_s"), std::string::npos);
    EXPECT_NE(made({.history_s = stream::kMaxHistorySeconds + 1}).find("history_s"), std::string::npos);
    EXPECT_NE(made({.gating = static_cast<TemplateGating>(7)}).find("gating 7"), std::string::npos);
}

TEST(FrameStageOptions, StreamAttributesTheKinematicsCannotRunAreRefusedByName) {
    const sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 2, 49));
    const StreamSetup good = setup_for(s.motion);
    auto set_up = [](const StreamSetup& setup) {
        return refusal([&] {
            stream::FrameStage stage(kNoPatterns);
            stage.setup(setup);
        });
    };
    EXPECT_EQ(set_up(good), "");
    StreamSetup bad = good;
    bad.skeleton.nodes.clear();
    EXPECT_NE(set_up(bad).find("the skeleton has no node"), std::string::npos);
    bad = good;
    bad.skeleton.nodes[2].parent = 5;
    EXPECT_NE(set_up(bad).find("skeleton node 2"), std::string::npos);
    bad = good;
    bad.rig.node[3] = static_cast<int>(good.skeleton.nodes.size());
    EXPECT_NE(set_up(bad).find("standard joint 3 is mapped to node"), std::string::npos);
    bad = good;
    bad.rig.node[0] = -1;
    EXPECT_NE(set_up(bad).find("standard joint 0"), std::string::npos);
    for (double fps : {0.0, -120.0, std::nan(""), stream::kMaxStreamFps * 2}) {
        bad = good;
        bad.fps = fps;
        EXPECT_NE(set_up(bad).find(": fps "), std::string::npos) << fps;
    }
    bad = good;
    bad.units.hip_width = std::numeric_limits<float>::infinity();
    EXPECT_NE(set_up(bad).find("a body unit is not finite"), std::string::npos);
    bad.name = "vmc:127.0.0.1:39539";
    EXPECT_EQ(set_up(bad).rfind("frame stage: vmc:127.0.0.1:39539: ", 0), 0u);  // the stream named
}

// A precondition of the stage (finish() only after setup()) broken: the assert in
// frame_stage.cpp, compiled into the library, stops the program.
TEST(Assertions, ABrokenPreconditionStopsTheProgram) {
#ifdef NDEBUG
    GTEST_SKIP() << "assertions are compiled out of this build (NDEBUG); the sanitizer builds "
                    "(scripts/test.sh --asan, --tsan, --fuzz) and -DKINEDEX_ASSERTS=ON compile them in";
#else
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_DEATH(
        {
            stream::FrameStage stage(kNoPatterns);
            stage.finish();
        },
        "ready\\(\\)");
#endif
}

}  // namespace
}  // namespace kinedex::test
