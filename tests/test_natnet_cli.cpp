// `kinedex send --to natnet:` (a Motive-like server) into `kinedex stream --device natnet:`
// over loopback fires the triggers `kinedex replay` fires on the same clip: sim motion and
// a real HDM05 clip, NatNet 3.1 and 4.1 layouts, bones local or global, and with drops,
// reordering and truncation on the way.
#include <filesystem>

#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
    return scratch_dir("kinedex_natnet_cli");
}

using Streamed = StreamedLines;

// Motive's baseline skeleton has no finger bone: the stream puts the fingers on the
// forearm's line past the wrist, where the clip has them at the hand's own bone, and the
// neck and shoulders hang from Chest (no upper chest), so a feature may change a few
// frames apart. A template learned with negatives warps up to 3x (max_warp 3), and then
// such a change can move the first column within its threshold by several columns of the
// same gesture (docs/design.md, "Merged with the wider warp").
constexpr int kFramesApart = 36;

TEST(NatNetCli, SimMotionServedFiresWhatReplayFiresInBothLayouts) {
    const std::string patterns = sim_action_patterns(scratch()), clip = sim_session(scratch(), "perf_c.bvh", 13, 12);
    const std::vector<StreamedTrigger> want = replay_lines(clip, patterns).triggers;
    ASSERT_FALSE(want.empty());
    for (const char* options : {"--speed 4", "--speed 4 --natnet-version 3.1 --natnet-coordinates global"}) {
        SCOPED_TRACE(options);
        const Streamed got = stream_while_serving("natnet", patterns, clip, options);
        expect_same_triggers(want, got.triggers, kFramesApart);
        ASSERT_FALSE(got.events.empty());
        EXPECT_EQ(got.events.front(), "connected");
        EXPECT_EQ(got.summary["source"]["lost"], 0);
        EXPECT_EQ(got.summary["source"]["wrong_model"], 0);
    }
}

TEST(NatNetCli, ARealClipServedFiresWhatReplayFires) {
    KINEDEX_REQUIRE_DATA();
    // A pattern from four of actor bd's kicks; served, a fifth.
    const KickClip kick = hdm05_kick(scratch());
    ASSERT_FALSE(kick.clip.empty());
    const std::string &clip = kick.clip, &patterns = kick.patterns;
    const std::vector<StreamedTrigger> want = replay_lines(clip, patterns).triggers;
    ASSERT_FALSE(want.empty());
    expect_same_triggers(want, stream_while_serving("natnet", patterns, clip, "--speed 2").triggers, kFramesApart);
}

TEST(NatNetCli, DropsReorderingAndTruncationOnTheWayAreCountedAndTheGesturesStillFire) {
    const std::string patterns = sim_action_patterns(scratch()), clip = sim_session(scratch(), "perf_c.bvh", 13, 12);
    const Streamed got =
        stream_while_serving("natnet", patterns, clip, "--speed 4 --drop 0.01 --reorder 0.01 --truncate 0.01");
    const auto& c = got.summary["source"];
    EXPECT_GT(c["truncated"].get<int>(), 0);
    EXPECT_GT(c["late_packets"].get<int>(), 0);
    EXPECT_GT(c["lost"].get<int>(), 0);
    EXPECT_GE(got.triggers.size(), replay_lines(clip, patterns).triggers.size() / 2);
}

}  // namespace
}  // namespace kinedex::test
