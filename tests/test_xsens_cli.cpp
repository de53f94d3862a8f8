// `kinedex send --to xsens:` into `kinedex stream --device xsens:` over loopback fires the
// triggers `kinedex replay` fires on the same clip: sim motion and a real HDM05 clip, a pose
// whole or split over datagrams, and with drops, reordering and truncation on the way.
#include <filesystem>

#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
    return scratch_dir("kinedex_xsens_cli");
}

using Streamed = StreamedLines;

// MVN has no finger segment: the stream puts the fingers on the forearm's line past the
// wrist, where the clip has them at the hand's own bone, so a feature of the hands may
// change a few frames apart.
constexpr int kFramesApart = 5;

void expect_same_triggers(const std::vector<StreamedTrigger>& want, const std::vector<StreamedTrigger>& got) {
    test::expect_same_triggers(want, got, kFramesApart);
}

TEST(XsensCli, SimMotionSentFiresWhatReplayFiresWholeOrSplit) {
    const std::string patterns = sim_action_patterns(scratch()), clip = sim_session(scratch(), "perf_c.bvh", 13, 12);
    const std::vector<StreamedTrigger> want = replay_lines(clip, patterns).triggers;
    for (const char* options : {"--speed 4", "--speed 4 --split 9"}) {
        SCOPED_TRACE(options);
        const Streamed got = stream_while_sending("xsens", patterns, clip, options);
        expect_same_triggers(want, got.triggers);
        ASSERT_FALSE(got.events.empty());
        EXPECT_EQ(got.events.front(), "connected");
        EXPECT_EQ(got.summary["source"]["lost"], 0);
        EXPECT_EQ(got.summary["source"]["incomplete_poses"], 0);
    }
}

TEST(XsensCli, ARealClipSentFiresWhatReplayFires) {
    KINEDEX_REQUIRE_DATA();
    // A pattern from four of actor bd's kicks; sent, a fifth.
    const KickClip kick = hdm05_kick(scratch());
    ASSERT_FALSE(kick.clip.empty());
    const std::string &clip = kick.clip, &patterns = kick.patterns;
    expect_same_triggers(replay_lines(clip, patterns).triggers,
                         stream_while_sending("xsens", patterns, clip, "--speed 2").triggers);
}

TEST(XsensCli, DropsReorderingAndTruncationOnTheWayAreCountedAndTheGesturesStillFire) {
    const std::string patterns = sim_action_patterns(scratch()), clip = sim_session(scratch(), "perf_c.bvh", 13, 12);
    const Streamed got = stream_while_sending("xsens", patterns, clip,
                                              "--speed 4 --split 12 --drop 0.01 --reorder 0.01 --truncate 0.01");
    const auto& c = got.summary["source"];
    EXPECT_GT(c["truncated"].get<int>(), 0);
    EXPECT_GT(c["late_datagrams"].get<int>(), 0);  // the reordered poses
    EXPECT_GT(c["lost"].get<int>(), 0);
    EXPECT_GT(c["incomplete_poses"].get<int>(), 0);  // a truncated half of a split pose
    EXPECT_GE(got.triggers.size(), replay_lines(clip, patterns).triggers.size() / 2);
}

}  // namespace
}  // namespace kinedex::test
