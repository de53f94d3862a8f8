// `kinedex send --to rokoko:` into `kinedex stream --device rokoko:` over loopback fires the
// triggers `kinedex replay` fires on the same clip: sim motion and a real HDM05 clip, and
// with drops, reordering and truncated JSON on the way; `?actor=NAME` follows the name.
#include <filesystem>

#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
    return scratch_dir("kinedex_rokoko_cli");
}

using Streamed = StreamedLines;

// The stream's skeleton is the humanoid one the sender's joints make (its lengths from the
// first frame), not the clip's, so a feature near its threshold may change a few frames apart.
constexpr int kFramesApart = 5;

void expect_same_triggers(const std::vector<StreamedTrigger>& want, const std::vector<StreamedTrigger>& got) {
    test::expect_same_triggers(want, got, kFramesApart);
}

TEST(RokokoCli, SimMotionSentFiresWhatReplayFires) {
    const std::string patterns = sim_action_patterns(scratch()), clip = sim_session(scratch(), "perf_c.bvh", 13, 12);
    const std::vector<StreamedTrigger> want = replay_lines(clip, patterns).triggers;
    ASSERT_FALSE(want.empty());
    const Streamed got = stream_while_sending("rokoko", patterns, clip, "--speed 4 --actor Jo", "?actor=Jo");
    expect_same_triggers(want, got.triggers);
    ASSERT_FALSE(got.events.empty());
    EXPECT_EQ(got.events.front(), "connected");
    EXPECT_EQ(got.summary["source"]["lost"], 0);
    EXPECT_EQ(got.summary["source"]["without_actor"], 0);
}

TEST(RokokoCli, ARealClipSentFiresWhatReplayFires) {
    KINEDEX_REQUIRE_DATA();
    // A pattern from four of actor bd's kicks; sent, a fifth.
    const KickClip kick = hdm05_kick(scratch());
    ASSERT_FALSE(kick.clip.empty());
    const std::string &clip = kick.clip, &patterns = kick.patterns;
    const std::vector<StreamedTrigger> want = replay_lines(clip, patterns).triggers;
    ASSERT_FALSE(want.empty());
    expect_same_triggers(want, stream_while_sending("rokoko", patterns, clip, "--speed 2").triggers);
}

TEST(RokokoCli, DropsReorderingAndTruncatedJsonOnTheWayAreCountedAndTheGesturesStillFire) {
    const std::string patterns = sim_action_patterns(scratch()), clip = sim_session(scratch(), "perf_c.bvh", 13, 12);
    const Streamed got =
        stream_while_sending("rokoko", patterns, clip, "--speed 4 --drop 0.01 --reorder 0.01 --truncate 0.01");
    const auto& c = got.summary["source"];
    EXPECT_GT(c["truncated"].get<int>(), 0);
    EXPECT_GT(c["late"].get<int>(), 0);  // the reordered frames
    EXPECT_GT(c["lost"].get<int>(), 0);
    EXPECT_GE(got.triggers.size(), replay_lines(clip, patterns).triggers.size() / 2);
}

}  // namespace
}  // namespace kinedex::test
