// Several performers in one network stream, end to end over loopback with the real
// protocols: `kinedex send --to SCHEME:... A --with B` (two sim performers) into `kinedex
// stream --device SCHEME:...` fires each performer's own triggers, tagged with its name,
// the triggers of that performer's clip streamed alone.
#include <sys/socket.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

fs::path scratch() {
    return scratch_dir("kinedex_performers_cli");
}

std::vector<StreamedTrigger> of(const StreamedLines& lines, const std::string& performer) {
    std::vector<StreamedTrigger> out;
    for (const StreamedTrigger& t : lines.triggers)
        if (t.performer == performer) out.push_back(t);
    return out;
}

struct TwoClips {
    std::string patterns, a, b;
};
const TwoClips& two_clips() {
    static const TwoClips c = [] {
        TwoClips t;
        t.patterns = sim_action_patterns(scratch());
        t.a = sim_session(scratch(), "perf_c.bvh", 13, 12);
        t.b = sim_session(scratch(), "perf_d.bvh", 14, 10);
        return t;
    }();
    return c;
}

// One network source's way in: its device URI and send target ({port} stands for the
// port), and whether the sender serves first (Motive is up before its clients) or the
// listener listens first.
struct Scheme {
    std::string device, to;
    bool server_first = false;
};

// `clips` sent (the first as FILE, the others --with) into `kinedex stream --device`.
StreamedLines stream_clips(const Scheme& scheme, const std::string& clips) {
    const int port = free_local_port(SOCK_DGRAM);
    auto with_port = [port](std::string s) {
        s.replace(s.find("{port}"), 6, std::to_string(port));
        return s;
    };
    const std::string patterns = two_clips().patterns;
    const std::string send = "send --to " + with_port(scheme.to) + " " + clips + " --speed 4";
    const std::string listen = "stream --device " + with_port(scheme.device) + " --patterns" + patterns + " --json";
    if (scheme.server_first) {
        KinedexProcess server(send);
        expect_listening(port, SOCK_DGRAM);
        KinedexProcess receiver(listen);
        EXPECT_EQ(server.wait(), 0) << server.err();
        expect_all_read(receiver);
        EXPECT_EQ(receiver.interrupt(), 0) << receiver.err();
        return parse_json_lines(receiver.out());
    }
    KinedexProcess receiver(listen);
    expect_listening(port, SOCK_DGRAM);
    const CliRun sent = run_kinedex(send);
    EXPECT_EQ(sent.status, 0) << sent.err;
    expect_all_read(receiver);
    EXPECT_EQ(receiver.interrupt(), 0) << receiver.err();
    return parse_json_lines(receiver.out());
}

// Both performers in one stream, then each alone through the same protocol (what the
// source's own tests compare with `kinedex replay`, within their tolerance): each
// performer's triggers, tagged with its name, are those it fires alone, at the same frames.
void expect_each_as_alone(const Scheme& two, const Scheme& one, const std::string& first, const std::string& second) {
    const TwoClips& c = two_clips();
    const StreamedLines both = stream_clips(two, c.a + " --with " + c.b);
    EXPECT_EQ(both.summary["source"]["performers"], 2);
    EXPECT_EQ(of(both, first).size() + of(both, second).size(), both.triggers.size()) << "every trigger is tagged";
    for (const auto& [name, clip] : {std::pair{first, c.a}, std::pair{second, c.b}}) {
        SCOPED_TRACE("performer " + name);
        const StreamedLines alone = stream_clips(one, clip);
        ASSERT_GE(alone.triggers.size(), 3u);
        for (const StreamedTrigger& t : alone.triggers) EXPECT_EQ(t.performer, "") << "one performer: no name";
        expect_same_triggers(alone.triggers, of(both, name), 0);
        EXPECT_EQ(of(both, name).size(), alone.triggers.size());
        // And near `kinedex replay` of the clip (the source's own tests hold it to its tolerance).
        EXPECT_NEAR(static_cast<double>(replay_lines(clip, c.patterns).triggers.size()),
                    static_cast<double>(alone.triggers.size()), 1);
    }
}

TEST(PerformersCli, TwoMvnCharactersEachFireTheirOwnTriggers) {
    expect_each_as_alone({"xsens:{port}?performers=2", "xsens:127.0.0.1:{port}"},
                         {"xsens:{port}", "xsens:127.0.0.1:{port}"}, "0", "1");
}

TEST(PerformersCli, TwoRokokoActorsEachFireTheirOwnTriggers) {
    expect_each_as_alone({"rokoko:{port}?performers=2", "rokoko:127.0.0.1:{port}"},
                         {"rokoko:{port}", "rokoko:127.0.0.1:{port}"}, "Performer", "Performer2");
}

TEST(PerformersCli, TwoMotiveSkeletonsEachFireTheirOwnTriggers) {
    const Scheme natnet{"natnet:127.0.0.1:{port}?wait=20", "natnet:127.0.0.1:{port}", true};
    expect_each_as_alone(natnet, natnet, "Skeleton", "Skeleton2");
}

// A second Motive skeleton walking in midway (`send --natnet-late-from`) is described again,
// taken in and fires its own triggers, tagged with its asset's name; the first's, unnamed
// while it was alone, are named from then on.
TEST(PerformersCli, AMotiveSkeletonWalkingInMidwayFiresItsOwnTriggers) {
    const TwoClips& c = two_clips();
    const Scheme natnet{"natnet:127.0.0.1:{port}?wait=20", "natnet:127.0.0.1:{port}", true};
    const StreamedLines both = stream_clips(natnet, c.a + " --with " + c.b + " --natnet-late-from 3");
    EXPECT_EQ(both.summary["source"]["performers"], 2);
    EXPECT_EQ(both.summary["source"]["late_bodies"], 1);
    EXPECT_GE(both.summary["source"]["model_requests"].get<int>(), 1);
    EXPECT_EQ(both.summary["source"]["models_changed"], 1);
    EXPECT_FALSE(of(both, "Skeleton2").empty()) << "the late skeleton's triggers, named";
    EXPECT_EQ(of(both, "").size() + of(both, "Skeleton").size() + of(both, "Skeleton2").size(), both.triggers.size());
}

}  // namespace
}  // namespace kinedex::test
