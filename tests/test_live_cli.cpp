// The live commands end to end, as a performer runs them: `kinedex send` into
// `kinedex stream` over loopback (VMC and Axis), faults on the way, `record`, then
// `learn --labels`, then a new performer streamed.
#include <sys/socket.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A folder for the tests' files, removed when the tests end.
fs::path scratch() {
    return scratch_dir("kinedex_live_cli");
}

using Process = KinedexProcess;
using Stream = StreamedLines;
using Trigger = StreamedTrigger;

int run(const std::string& args) {
    return run_kinedex(args).status;
}

std::string sim_file(const std::string& name, int seed, int seconds) {
    const std::string path = (scratch() / name).string();
    if (!fs::exists(path)) {
        EXPECT_EQ(run("sim -o " + path + " --seed " + std::to_string(seed) + " --seconds " + std::to_string(seconds)),
                  0);
    }
    return path;
}

struct LabelRow {
    std::string action;
    long start, end;
};
std::vector<LabelRow> sim_labels(const std::string& motion) {
    std::ifstream in(fs::path(motion).replace_extension(".labels.tsv"));
    std::vector<LabelRow> out;
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
        std::stringstream f(line);
        LabelRow r;
        f >> r.action >> r.start >> r.end;
        out.push_back(r);
    }
    return out;
}

// Patterns learned from a sim performer's labelled actions (the others as negatives).
std::string learned_patterns(const std::string& labels, const std::vector<std::string>& classes) {
    std::string list;
    for (const auto& c : classes) {
        const std::string out =
            (scratch() / ("p_" + c + "_" + fs::path(labels).stem().stem().string() + ".json")).string();
        EXPECT_EQ(run("learn --labels " + labels + " --class " + c + " --name " + c + " -o " + out), 0) << c;
        list += " " + out;
    }
    return list;
}

const std::vector<std::string> kClasses = {"wave", "clap", "kick_left", "squat", "jump", "punch"};

// `stream --device URI` while `send` plays FILE; the streamed JSON lines.
// `port` is the device's (UDP).
Stream stream_while_sending(const std::string& device, int port, const std::string& patterns, const std::string& send) {
    Process receiver("stream --device '" + device + "' --patterns" + patterns + " --json");
    expect_listening(port, SOCK_DGRAM);
    EXPECT_EQ(run("send " + send), 0);
    expect_all_read(receiver);
    EXPECT_EQ(receiver.interrupt(), 0) << receiver.err();
    return parse_json_lines(receiver.out());
}

Stream replay(const std::string& file, const std::string& patterns) {
    Process p("replay " + file + " --speed max --json --patterns" + patterns);
    EXPECT_EQ(p.wait(), 0) << p.err();
    return parse_json_lines(p.out());
}

TEST(LiveCli, VmcSentAtRealTimeFiresWhatReplayFires) {
    const std::string a = sim_file("perf_a.bvh", 3, 40), clip = sim_file("perf_c.bvh", 13, 12);
    const std::string patterns = learned_patterns(fs::path(a).replace_extension(".labels.tsv").string(), kClasses);
    const int port = free_local_port(SOCK_DGRAM);
    const Stream got = stream_while_sending("vmc:" + std::to_string(port), port, patterns,
                                            "--to vmc:127.0.0.1:" + std::to_string(port) + " " + clip + " --speed 1");
    expect_same_triggers(replay(clip, patterns).triggers, got.triggers, 1);
    EXPECT_EQ(got.events.front(), "connected");
    EXPECT_EQ(got.summary["source"]["lost"], 0);
    // What the kernel dropped is reported beside them (how many depends on the machine's load).
    EXPECT_TRUE(got.summary["source"].contains("kernel_dropped")) << got.summary.dump();
}

TEST(LiveCli, VmcOfARealClipFiresWhatReplayFires) {
    KINEDEX_REQUIRE_DATA();
    // A pattern from four of actor bd's kicks; sent, a fifth.
    const std::string hdm = data_dir() + "/hdm05/train/6/";
    std::string patterns;
    {
        const std::string out = (scratch() / "kick_bd.json").string();
        std::string clips;
        for (const auto& e : fs::directory_iterator(hdm))
            for (const char* take : {"001", "002", "003", "004"})
                if (e.path().filename().string().starts_with(std::string("HDM_bd_kickLFront1Reps_") + take))
                    clips += " " + e.path().string();
        ASSERT_EQ(run("learn --name kick -o " + out + clips), 0);
        patterns = " " + out;
    }
    std::string clip;
    for (const auto& e : fs::directory_iterator(hdm))
        if (e.path().filename().string().starts_with("HDM_bd_kickLFront1Reps_005")) clip = e.path().string();
    ASSERT_FALSE(clip.empty());
    const int port = free_local_port(SOCK_DGRAM);
    const Stream got = stream_while_sending("vmc:" + std::to_string(port), port, patterns,
                                            "--to vmc:127.0.0.1:" + std::to_string(port) + " " + clip + " --speed 2");
    expect_same_triggers(replay(clip, patterns).triggers, got.triggers, 1);
}

TEST(LiveCli, AxisBinaryAndStringFireWhatReplayFires) {
    const std::string a = sim_file("perf_a.bvh", 3, 40), clip = sim_file("perf_c.bvh", 13, 12);
    const std::string patterns = learned_patterns(fs::path(a).replace_extension(".labels.tsv").string(), kClasses);
    const std::vector<Trigger> want = replay(clip, patterns).triggers;
    for (const char* format : {"binary", "string"}) {
        const int port = free_local_port(SOCK_STREAM);
        // The string form numbers no frame: its receiver counts them at the stream's rate, so it is sent at it.
        const std::string speed = format == std::string("binary") ? "4" : "1";
        Process server("send --to axis:" + std::to_string(port) + " " + clip + " --speed " + speed + " --axis-format " +
                       format);
        expect_listening(port, SOCK_STREAM);
        Process receiver("stream --device 'axis:127.0.0.1:" + std::to_string(port) + "?skeleton=" + clip +
                         "' --json --patterns" + patterns);
        EXPECT_EQ(server.wait(), 0) << server.err();
        expect_all_read(receiver);
        EXPECT_EQ(receiver.interrupt(), 0) << receiver.err();
        const Stream got = parse_json_lines(receiver.out());
        expect_same_triggers(want, got.triggers, format == std::string("binary") ? 0 : 1);
    }
}

TEST(LiveCli, JitterDropsAndReorderingStillFireAndAreCounted) {
    const std::string a = sim_file("perf_a.bvh", 3, 40), clip = sim_file("perf_c.bvh", 13, 12);
    const std::string patterns = learned_patterns(fs::path(a).replace_extension(".labels.tsv").string(), kClasses);
    const int port = free_local_port(SOCK_DGRAM);
    const Stream got = stream_while_sending("vmc:" + std::to_string(port), port, patterns,
                                            "--to vmc:127.0.0.1:" + std::to_string(port) + " " + clip +
                                                " --speed 2 --jitter-ms 6 --drop 0.03 --reorder 0.03 --seed 4");
    // A lost frame repeats the one before (the per-frame stage fills the gap): the triggers
    // come on the replay's frames, or within a template column (4 frames at 120 Hz): a
    // repeated frame on a column the templates read moves a match by that column.
    expect_same_triggers(replay(clip, patterns).triggers, got.triggers, 4);
    EXPECT_GT(got.summary["source"]["lost"].get<int>(), 10) << got.summary.dump();
    EXPECT_GT(got.summary["source"]["late"].get<int>(), 10) << got.summary.dump();
}

TEST(LiveCli, RecordLearnFromLabelsThenANewPerformerFires) {
    // Performer A recorded over VMC, its actions labelled on the recording; performer B,
    // never seen, streamed over VMC.
    const std::string a = sim_file("perf_a.bvh", 3, 40), b = sim_file("perf_b.bvh", 9, 40);
    const std::string rec = (scratch() / "rec_a.bvh").string();
    const int port = free_local_port(SOCK_DGRAM);
    {
        Process recorder("record --device 'vmc:" + std::to_string(port) + "?fps=120' -o " + rec);
        expect_listening(port, SOCK_DGRAM);
        ASSERT_EQ(run("send --to vmc:127.0.0.1:" + std::to_string(port) + " " + a + " --speed 8"), 0);
        expect_all_read(recorder);
        ASSERT_EQ(recorder.interrupt(), 0) << recorder.err();
    }
    const std::string labels = (scratch() / "rec_a.labels.tsv").string();
    {
        std::ofstream out(labels);
        out << "file\tstart\tend\tlabel\n";
        for (const auto& l : sim_labels(a))
            out << "rec_a.bvh\t" << l.start << "\t" << l.end << "\t" << l.action << "\n";
    }
    const std::string patterns = learned_patterns(labels, kClasses);
    const Stream got = stream_while_sending("vmc:" + std::to_string(port), port, patterns,
                                            "--to vmc:127.0.0.1:" + std::to_string(port) + " " + b + " --speed 8");
    // A fire is right when it falls in an instance of its action (or half a second after).
    std::vector<LabelRow> instances;
    for (const auto& l : sim_labels(b))
        if (std::find(kClasses.begin(), kClasses.end(), l.action) != kClasses.end()) instances.push_back(l);
    auto right = [](const Trigger& t, const LabelRow& l) {
        return t.name == l.action && t.frame >= l.start && t.frame <= l.end + 60;
    };
    int found = 0, correct = 0;
    for (const auto& l : instances)
        found += std::any_of(got.triggers.begin(), got.triggers.end(), [&](const Trigger& t) { return right(t, l); });
    for (const auto& t : got.triggers)
        correct += std::any_of(instances.begin(), instances.end(), [&](const LabelRow& l) { return right(t, l); });
    const double recall = static_cast<double>(found) / instances.size(),
                 precision = got.triggers.empty() ? 0 : static_cast<double>(correct) / got.triggers.size();
    std::printf("new performer: recall %.2f (%d of %zu), precision %.2f (%d of %zu)\n", recall, found, instances.size(),
                precision, correct, got.triggers.size());
    EXPECT_GE(recall, 0.8);
    EXPECT_GE(precision, 0.8);
}

TEST(LiveCli, RecordMarksExamplesWithEnter) {
    const std::string clip = sim_file("perf_c.bvh", 13, 12);
    const std::string rec = (scratch() / "marked.bvh").string();
    const int port = free_local_port(SOCK_DGRAM);
    Process recorder("record --marks --device 'vmc:" + std::to_string(port) + "?fps=120' -o " + rec, true);
    expect_listening(port, SOCK_DGRAM);
    Process sender("send --to vmc:127.0.0.1:" + std::to_string(port) + " " + clip + " --speed 1");
    std::this_thread::sleep_for(1500ms);
    recorder.write_line("kick");
    std::this_thread::sleep_for(1000ms);
    recorder.write_line("");
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(recorder.interrupt(), 0) << recorder.err();
    sender.interrupt();
    std::ifstream in(fs::path(rec).replace_extension(".labels.tsv"));
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    EXPECT_EQ(header, "file\tstart\tend\tlabel");
    std::stringstream f(row);
    std::string file, label;
    long start = 0, end = 0;
    f >> file >> start >> end >> label;
    EXPECT_EQ(file, "marked.bvh");
    EXPECT_EQ(label, "kick");
    EXPECT_NEAR(end - start, 120, 30) << "a second apart at 120 fps";
    EXPECT_GT(start, 60);
}

TEST(LiveCli, NoSenderAndBadUrisAreClearErrors) {
    const int port = free_local_port(SOCK_DGRAM);
    Process waiting("stream --device 'vmc:" + std::to_string(port) + "?wait=0.5' --patterns x.json");
    EXPECT_EQ(waiting.wait(), 1);
    EXPECT_NE(waiting.err().find("no complete VMC frame within 0.5 s (nothing was received"), std::string::npos)
        << waiting.err();
    Process bad("stream --device vmc:99999 --patterns x.json");
    EXPECT_EQ(bad.wait(), 1);
    EXPECT_NE(bad.err().find("'99999' is not a port"), std::string::npos) << bad.err();
    Process axis("stream --device axis:127.0.0.1:7001 --patterns x.json");
    EXPECT_EQ(axis.wait(), 1);
    EXPECT_NE(axis.err().find("needs ?skeleton=FILE.bvh"), std::string::npos) << axis.err();
}

}  // namespace
}  // namespace kinedex::test
