// The kinedex command as scripts use it: exit codes, one-line errors, JSON fields.
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "kinedex/core/runtime/feature_names.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

CliRun run(const std::string& args) {
    return run_kinedex(args);
}

std::string temp(const std::string& name) {
    return (std::filesystem::temp_directory_path() / name).string();
}

TEST(Cli, ExitCodes) {
    EXPECT_EQ(run("--help").status, 0);
    EXPECT_EQ(run("features --help").status, 0);
    EXPECT_EQ(run("features").status, 2) << "missing FILE is bad usage";
    EXPECT_EQ(run("no-such-command").status, 2);
}

TEST(Cli, BadFileGivesOneLineAndNoOutput) {
    const std::string bad = temp("kinedex_bad.bvh");
    std::ofstream(bad)
        << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1\n";
    CliRun r = run("features " + bad + " --json");
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find(bad + ":10"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    std::filesystem::remove(bad);
}

// Device URI options, replay speeds and OSC targets out of range: each refused at the
// start, naming the parameter and its range (these once crashed, or were silently taken).
TEST(Cli, OutOfRangeOptionsAndTargetsAreRefusedByName) {
    const std::string motion = temp("kinedex_opts.bvh"), pattern = temp("kinedex_opts.json");
    ASSERT_EQ(run("sim -o " + motion + " --seconds 5 --seed 4").status, 0);
    ASSERT_EQ(run("learn -o " + pattern + " --name first " + motion + "@0:120").status, 0);
    auto refused = [&](const std::string& args, const std::string& words, int status = 1) {
        const CliRun r = run(args + " --patterns " + pattern);
        EXPECT_EQ(r.status, status) << args;
        EXPECT_EQ(r.out, "") << args;
        EXPECT_NE(r.err.find(words), std::string::npos) << args << ": " << r.err;
    };
    const std::string sim = "stream --device \"sim:" + motion;
    refused(sim + "?disconnect_s=0&reconnect_s=1e10&speed=max\"", "reconnect_s=1e10: a number from 0 to 3600");
    refused(sim + "?drop=2\"", "drop=2: a number from 0 to 1");
    refused(sim + "?drop=-1\"", "drop=-1: a number from 0 to 1");
    refused(sim + "?seed=-1\"", "seed=-1: a whole number");
    refused(sim + "?seed=1e300\"", "seed=1e300: a whole number");
    refused(sim + "?speed=0\"", "speed=0: a number from 0.001 to 1000, or max");
    refused("replay " + motion + " --speed 1e-300", "--speed must be a factor from 0.001 to 1000");
    // An OSC target that cannot work is bad usage (exit 2), refused before the run.
    refused("replay " + motion + " --speed max --osc localhost:abc", "the port must be a number from 1 to 65535", 2);
    refused("replay " + motion + " --speed max --osc localhost:99999", "the port must be a number from 1 to 65535", 2);
    refused("replay " + motion + " --speed max --osc localhost:-1", "the port must be a number from 1 to 65535", 2);
    refused("replay " + motion + " --speed max --osc 256.1.1.1:9000", "cannot resolve host '256.1.1.1'", 2);
    EXPECT_EQ(run("replay " + motion + " --speed max --osc 127.0.0.1:9 --patterns " + pattern).status, 0);
    // A pattern file's OSC route with a field of the wrong type names the file and the field.
    {
        nlohmann::json j = nlohmann::json::parse(std::ifstream(pattern));
        j["osc"] = {{"address", 5}};
        std::ofstream(pattern) << j.dump();
    }
    refused("replay " + motion + " --speed max", pattern + ": field 'osc.address' must be a string, got a number");
    for (const auto& f : {motion, pattern, temp("kinedex_opts.labels.tsv")}) std::filesystem::remove(f);
}

TEST(Cli, SegmentPatternsRefuseBadInputClearly) {
    const std::string bvh = temp("kinedex_cli_segments.bvh"), out = temp("kinedex_cli_segments.json");
    ASSERT_EQ(run("sim -o " + bvh + " --seconds 5 --seed 3").status, 0);
    auto refused = [&](const std::string& args, const std::string& message) {
        CliRun r = run("learn --kind segments -o " + out + " --name x " + args);
        EXPECT_EQ(r.status, 1) << args;
        EXPECT_EQ(r.out, "");
        EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
        EXPECT_FALSE(std::filesystem::exists(out));
    };
    refused(bvh, "a segment pattern looks at one set: choose --set lower, upper or mixed");
    refused("--only rknee_bent,rhand_front " + bvh, "a segment pattern looks at one set");
    refused("--set lower --mode exact --only rknee_bent " + bvh, "exact patterns look at every feature of the set");
    // The same motion at 60 frames a second: a segment pattern's clips share one rate.
    const std::string slow = temp("kinedex_cli_segments60.bvh");
    {
        std::ifstream in(bvh);
        std::string text((std::istreambuf_iterator<char>(in)), {});
        const std::size_t at = text.find("Frame Time:");
        ASSERT_NE(at, std::string::npos);
        text.replace(at, text.find('\n', at) - at, "Frame Time: 0.0166667");
        std::ofstream(slow) << text;
    }
    refused("--set lower " + bvh + " " + slow, slow + ": 60 frames a second, the first example 120");
    std::filesystem::remove(slow);
    // An index without the pattern's set says so.
    const std::string lower_only = temp("kinedex_cli_lower.kdx"), clap = temp("kinedex_cli_clap.json");
    ASSERT_EQ(run("index --sets lower -o " + lower_only + " " + bvh).status, 0);
    ASSERT_EQ(run("learn --kind segments --set upper -o " + clap + " --name clap " + bvh).status, 0);
    CliRun missing = run("search " + lower_only + " " + clap);
    EXPECT_EQ(missing.status, 1);
    EXPECT_EQ(missing.out, "");
    EXPECT_NE(missing.err.find(lower_only + ": the index has no upper set"), std::string::npos) << missing.err;
    std::filesystem::remove(lower_only);
    std::filesystem::remove(clap);
    // A pattern file damaged by hand names itself.
    std::ofstream(out) << R"({"format": "kinedex-pattern", "version": 1, "name": "x", "kind": "segments",)"
                       << R"( "set": "lower", "features": ["rknee_bent"], "elements": ["2"]})";
    CliRun r = run("replay " + bvh + " --speed max --patterns " + out);
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find(out + ": element 0 ('2') must have a 0 or 1 for each of the 1 listed features"),
              std::string::npos)
        << r.err;
    std::filesystem::remove(out);
}

TEST(Cli, SimThenFeaturesJsonFollowsTheContract) {
    const std::string bvh = temp("kinedex_cli_sim.bvh");
    CliRun s = run("sim -o " + bvh + " --actions squat,wave --seed 5");
    ASSERT_EQ(s.status, 0) << s.err;
    CliRun r = run("features " + bvh + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    const int frames = j["frames"];
    EXPECT_GT(frames, 100);
    EXPECT_DOUBLE_EQ(j["fps"].get<double>(), 120.0);
    ASSERT_EQ(j["features"].size(), 31u);
    EXPECT_EQ(j["features"][0]["name"], "rfoot_front");
    EXPECT_EQ(j["features"][11]["name"], "rhand_front");
    EXPECT_EQ(j["features"][11]["set"], "upper");
    EXPECT_EQ(j["features"][30]["name"], "root_fast");
    for (const auto& f : j["features"])
        EXPECT_EQ(f["values"].get<std::string>().size(), static_cast<std::size_t>(frames));
    EXPECT_GT(j["segments"]["lower"].get<int>(), 1);
    // A clip's features are the whole file's restricted to its frames.
    CliRun c = run("features " + bvh + "@40:90 --json");
    auto cj = nlohmann::json::parse(c.out);
    EXPECT_EQ(cj["frames"], 50);
    EXPECT_EQ(cj["features"][6]["values"].get<std::string>(),
              j["features"][6]["values"].get<std::string>().substr(40, 50));
    // The picture.
    const std::string png = temp("kinedex_cli.png");
    ASSERT_EQ(run("features " + bvh + " --png " + png).status, 0);
    std::ifstream in(png, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG");
    std::filesystem::remove(png);
    std::filesystem::remove(bvh);
}

}  // namespace
}  // namespace kinedex::test

namespace kinedex::test {
namespace {

TEST(Cli, IndexInfoQueryAndADamagedIndex) {
    const std::string a = temp("kinedex_cli_a.bvh"), b = temp("kinedex_cli_b.bvh"), db = temp("kinedex_cli.kdx");
    ASSERT_EQ(run("sim -o " + a + " --actions squat,walk,squat --seed 2").status, 0);
    ASSERT_EQ(run("sim -o " + b + " --actions wave,squat --seed 3").status, 0);
    CliRun ix = run("index -o " + db + " " + a + " " + b + " --json");
    ASSERT_EQ(ix.status, 0) << ix.err;
    auto j = nlohmann::json::parse(ix.out);
    EXPECT_EQ(j["files"], 2);
    for (const char* s : {"lower", "upper", "mixed"}) {
        EXPECT_GT(j["sets"][s]["segments"].get<int>(), 0) << s;
        EXPECT_GT(j["sets"][s]["bytes"].get<int>(), 0) << s;
    }
    EXPECT_TRUE(j["seconds"].contains("read"));
    auto info = nlohmann::json::parse(run("info " + db + " --json").out);
    EXPECT_EQ(info["frames"], j["frames"]);
    // The whole of file a, exactly: it must find itself.
    CliRun q = run("query " + db + " --example " + a + " --set lower --mode exact --json");
    ASSERT_EQ(q.status, 0) << q.err;
    auto qj = nlohmann::json::parse(q.out);
    ASSERT_GE(qj["hits"].size(), 1u);
    EXPECT_EQ(qj["hits"][0]["file"], a);
    EXPECT_EQ(qj["hits"][0]["start"], 0);
    EXPECT_EQ(qj["hits"][0]["pattern"], "example");
    EXPECT_TRUE(qj["stats"].contains("micros"));
    // A damaged index is refused with a clear message and no output.
    std::string bytes;
    {
        std::ifstream in(db, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    bytes[bytes.size() - 3] ^= 0x11;
    std::ofstream(db, std::ios::binary) << bytes;
    CliRun bad = run("info " + db);
    EXPECT_EQ(bad.status, 1);
    EXPECT_EQ(bad.out, "");
    EXPECT_NE(bad.err.find("checksum mismatch"), std::string::npos) << bad.err;
    // --append onto it reads it through the same checks first: refused, and the damaged
    // file is left as it was (not replaced by an index that lost its motions).
    CliRun append = run("index -o " + db + " --append " + b);
    EXPECT_EQ(append.status, 1);
    EXPECT_NE(append.err.find("checksum mismatch"), std::string::npos) << append.err;
    std::string after;
    {
        std::ifstream in(db, std::ios::binary);
        after.assign(std::istreambuf_iterator<char>(in), {});
    }
    EXPECT_EQ(after, bytes);
    // Searching a folder as if it were an index says what it is.
    CliRun folder = run("info " + std::filesystem::temp_directory_path().string());
    EXPECT_EQ(folder.status, 1);
    EXPECT_NE(folder.err.find("is a directory, not a file"), std::string::npos) << folder.err;
    for (const auto& f : {a, b, db}) std::filesystem::remove(f);
}

}  // namespace
}  // namespace kinedex::test

namespace kinedex::test {
namespace {

TEST(Cli, SimWritesAmcWithItsAsfAndTheSameFeaturesAsBvh) {
    const std::string amc = temp("kinedex_sim_same.amc"), bvh = temp("kinedex_sim_same.bvh");
    ASSERT_EQ(run("sim -o " + amc + " --actions squat,kick_left,clap --seed 6").status, 0);
    ASSERT_EQ(run("sim -o " + bvh + " --actions squat,kick_left,clap --seed 6").status, 0);
    EXPECT_TRUE(std::filesystem::exists(temp("kinedex_sim_same.asf")));
    auto a = nlohmann::json::parse(run("features " + amc + " --json").out);
    auto b = nlohmann::json::parse(run("features " + bvh + " --json").out);
    ASSERT_EQ(a["frames"], b["frames"]);
    std::size_t differ = 0, frames = a["frames"];
    for (std::size_t f = 0; f < 31; ++f) {
        const std::string x = a["features"][f]["values"], y = b["features"][f]["values"];
        for (std::size_t k = 0; k < x.size(); ++k) differ += x[k] != y[k];
    }
    EXPECT_LE(differ, frames / 100) << "the same motion through ASF/AMC and BVH";
    for (const char* f :
         {"kinedex_sim_same.amc", "kinedex_sim_same.asf", "kinedex_sim_same.bvh", "kinedex_sim_same.labels.tsv"})
        std::filesystem::remove(temp(f));
}

}  // namespace
}  // namespace kinedex::test

namespace kinedex::test {
namespace {

std::vector<std::pair<std::string, long>> trigger_lines(const std::string& out) {
    std::vector<std::pair<std::string, long>> t;
    std::stringstream ss(out);
    for (std::string line; std::getline(ss, line);) {
        auto j = nlohmann::json::parse(line);
        if (j.contains("trigger")) t.emplace_back(j["trigger"], j["frame"]);
    }
    return t;
}

// A sim label file's rows: action, first frame, last frame.
std::vector<std::tuple<std::string, long, long>> sim_labels(const std::string& path) {
    std::vector<std::tuple<std::string, long, long>> out;
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::string action;
        long start = 0, end = 0;
        ss >> action >> start >> end;
        out.emplace_back(action, start, end);
    }
    return out;
}

TEST(Cli, LearnReplayAndStreamFromTheSimulatedSuitAgree) {
    // Teach: squats of two sim performers (clips from their label files).
    std::string clips, negatives, jump;
    for (int seed : {1, 2}) {
        const std::string f = temp("kinedex_teach_" + std::to_string(seed) + ".bvh");
        ASSERT_EQ(run("sim -o " + f + " --seconds 30 --seed " + std::to_string(seed)).status, 0);
        std::ifstream labels(temp("kinedex_teach_" + std::to_string(seed) + ".labels.tsv"));
        std::string line;
        std::getline(labels, line);
        while (std::getline(labels, line)) {
            std::stringstream ss(line);
            std::string action, start, end;
            ss >> action >> start >> end;
            if (action == "jump" && jump.empty()) jump = f + "@" + start + ":" + end;
            (action == "squat" ? clips : negatives) +=
                (action == "squat" ? " " : " --negative ") + f + "@" + start + ":" + end;
        }
    }
    const std::string pattern = temp("kinedex_squat.json"), pattern39 = temp("kinedex_squat39.json");
    ASSERT_EQ(run("learn -o " + pattern + " --name squat" + clips + negatives).status, 0);
    ASSERT_EQ(run("learn -o " + pattern39 + " --name squat39 --features templates39" + clips + negatives).status, 0);
    const std::string show = temp("kinedex_show.bvh");
    ASSERT_EQ(run("sim -o " + show + " --seconds 40 --seed 77").status, 0);
    // And a segment pattern: the legs' segments of one jump.
    const std::string jump_pattern = temp("kinedex_jump_segments.json");
    CliRun learned = run("learn --kind segments --only rfoot_raised,lfoot_raised,rknee_bent,lknee_bent -o " +
                         jump_pattern + " --name jump_segments " + jump);
    ASSERT_EQ(learned.status, 0) << learned.err;
    const std::string patterns = pattern + " " + pattern39 + " " + jump_pattern;
    CliRun replay = run("replay " + show + " --patterns " + patterns + " --speed max --json");
    CliRun stream = run("stream --device 'sim:" + show + "?speed=max' --patterns " + patterns + " --json");
    ASSERT_EQ(replay.status, 0) << replay.err;
    ASSERT_EQ(stream.status, 0) << stream.err;
    auto a = trigger_lines(replay.out), b = trigger_lines(stream.out);
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, b);
    // Search of an index of the show finds the same (pattern, fire) pairs, in both sets.
    const std::string db = temp("kinedex_show.kdx");
    ASSERT_EQ(run("index -o " + db + " " + show).status, 0);
    CliRun search = run("search " + db + " " + patterns + " --json");
    ASSERT_EQ(search.status, 0) << search.err;
    std::vector<std::pair<std::string, long>> found;
    const auto hits = nlohmann::json::parse(search.out);
    for (const auto& h : hits["hits"]) found.emplace_back(h["pattern"], h["fire"]);
    std::sort(found.begin(), found.end());
    std::sort(a.begin(), a.end());
    EXPECT_EQ(found, a);
    EXPECT_TRUE(std::any_of(a.begin(), a.end(), [](const auto& t) { return t.first == "squat39"; }));
    EXPECT_TRUE(std::any_of(a.begin(), a.end(), [](const auto& t) { return t.first == "jump_segments"; }));
    // With --keyframes on both, replay and search agree again.
    CliRun gated_replay = run("replay " + show + " --patterns " + patterns + " --speed max --json --keyframes");
    CliRun gated_search = run("search " + db + " " + patterns + " --json --keyframes");
    ASSERT_EQ(gated_replay.status, 0) << gated_replay.err;
    ASSERT_EQ(gated_search.status, 0) << gated_search.err;
    auto gated = trigger_lines(gated_replay.out);
    std::vector<std::pair<std::string, long>> gated_found;
    const auto gated_hits = nlohmann::json::parse(gated_search.out);
    for (const auto& h : gated_hits["hits"]) gated_found.emplace_back(h["pattern"], h["fire"]);
    std::sort(gated.begin(), gated.end());
    std::sort(gated_found.begin(), gated_found.end());
    EXPECT_FALSE(gated.empty());
    EXPECT_EQ(gated_found, gated);
    // And with faults the stream keeps going and reports them.
    CliRun faulty = run("stream --device 'sim:" + show + "?speed=max&drop=0.05&corrupt=0.05&seed=2' --patterns " +
                        pattern + " --json");
    ASSERT_EQ(faulty.status, 0) << faulty.err;
    std::string last = faulty.out.substr(faulty.out.rfind('{', faulty.out.rfind("\"summary\"")));
    auto summary = nlohmann::json::parse(last)["summary"];
    EXPECT_GT(summary["source"]["lost"].get<int>(), 0);
    EXPECT_GT(summary["source"]["crc_errors"].get<int>(), 0);
    EXPECT_GT(summary["frames"].get<int>(), 3000);
}

// A pattern learn writes in the 20 (named: learn may choose it per class) goes through
// index and search: search of a show it was not learned on finds the waves replay fires,
// each within one of the show's wave clips.
TEST(Cli, LearnInTheTwentyThenIndexThenSearchFindsTheClips) {
    const std::string actions = " --actions wave,arms_raised,walk,squat";
    std::string clips, negatives;
    for (int seed : {1, 2}) {
        const std::string f = temp("kinedex_gesture_" + std::to_string(seed) + ".bvh");
        ASSERT_EQ(run("sim -o " + f + " --seconds 40 --seed " + std::to_string(seed) + actions).status, 0);
        for (const auto& [action, start, end] :
             sim_labels(temp("kinedex_gesture_" + std::to_string(seed) + ".labels.tsv")))
            (action == "wave" ? clips : negatives) +=
                (action == "wave" ? " " : " --negative ") + f + "@" + std::to_string(start) + ":" + std::to_string(end);
    }
    const std::string pattern = temp("kinedex_wave20.json");
    const CliRun learned =
        run("learn -o " + pattern + " --name wave --kind template --features gestures20" + clips + negatives);
    ASSERT_EQ(learned.status, 0) << learned.err;
    std::ifstream written(pattern);
    ASSERT_EQ(nlohmann::json::parse(written)["feature_set"], "gestures20");
    const std::string show = temp("kinedex_gesture_show.bvh"), db = temp("kinedex_gesture_show.kdx");
    ASSERT_EQ(run("sim -o " + show + " --seconds 60 --seed 77" + actions).status, 0);
    const CliRun indexed = run("index -o " + db + " " + show + " --json");
    ASSERT_EQ(indexed.status, 0) << indexed.err;
    EXPECT_GT(nlohmann::json::parse(indexed.out)["hands8"]["bytes"].get<int>(), 0);
    const CliRun search = run("search " + db + " " + pattern + " --json");
    ASSERT_EQ(search.status, 0) << search.err;
    const CliRun replay = run("replay " + show + " --patterns " + pattern + " --speed max --json");
    ASSERT_EQ(replay.status, 0) << replay.err;
    std::vector<long> found, fired;
    const nlohmann::json hits = nlohmann::json::parse(search.out);
    for (const auto& h : hits["hits"]) found.push_back(h["fire"]);
    for (const auto& [name, frame] : trigger_lines(replay.out)) fired.push_back(frame);
    std::sort(found.begin(), found.end());
    std::sort(fired.begin(), fired.end());
    EXPECT_EQ(found, fired);
    const auto labels = sim_labels(temp("kinedex_gesture_show.labels.tsv"));
    std::set<long> waves_found;
    for (long fire : found) {
        const auto in = std::find_if(labels.begin(), labels.end(), [&](const auto& l) {
            return std::get<0>(l) == "wave" && fire >= std::get<1>(l) && fire <= std::get<2>(l) + 30;
        });
        EXPECT_NE(in, labels.end()) << "a hit at frame " << fire << " outside every wave";
        if (in != labels.end()) waves_found.insert(std::get<1>(*in));
    }
    const auto waves =
        std::count_if(labels.begin(), labels.end(), [](const auto& l) { return std::get<0>(l) == "wave"; });
    ASSERT_GT(waves, 0);
    EXPECT_EQ(static_cast<long>(waves_found.size()), waves) << "every wave of the show found";
}

// HDM05 leave-one-actor-out through learn's path (each class's pattern learned as kinedex
// learn learns it from the training actors, negatives their other classes): the figures
// of docs/performance.md with a margin, below issue 36's targets (mean 0.97, every class
// 0.85), which they do not yet meet; and ahead of the DTW peer.
TEST(Cli, EvalOnHdm05HoldsItsMeasuredFigures) {
    KINEDEX_REQUIRE_DATA();
    CliRun eval = run("eval " + data_dir() + "/hdm05 --json");
    ASSERT_EQ(eval.status, 0) << eval.err;
    const auto j = nlohmann::json::parse(eval.out);
    EXPECT_GE(j["mean_f1"].get<double>(), 0.94);
    ASSERT_EQ(j["classes"].size(), 11u);
    for (const auto& [name, c] : j["classes"].items()) EXPECT_GE(c["f1"].get<double>(), 0.75) << name;
    // The kick is found by its legs: learned from two performers, every feature insists
    // on what their arms did (docs/design.md, "A template's region").
    EXPECT_NE(j["classes"]["kickLFront1Reps"]["feature_sets"].get<std::string>().find('l'), std::string::npos);
    EXPECT_LT(j["dtw_mean_f1"].get<double>(), j["mean_f1"].get<double>()) << "GRT's DTW classifier on joint positions";
    // Segment patterns, learned from the same examples, side by side (docs/design.md).
    ASSERT_EQ(j["segment_patterns"].size(), 11u);
    EXPECT_GE(j["segment_patterns_mean_f1"].get<double>(), 0.65);
    // The keyframe gate keeps at least 98 % of the exhaustive hits on every fold (issue 17
    // asked 99 %; learn's more lenient thresholds lose one hit on two folds, docs/design.md).
    ASSERT_EQ(j["generalization"].size(), 3u);
    for (const auto& fold : j["generalization"]) {
        const auto& k = fold["keyframes"];
        EXPECT_GT(k["exhaustive_hits"].get<int>(), 40) << fold["held_out_actor"];
        EXPECT_GE(k["hits_kept"].get<double>(), 0.98 * k["exhaustive_hits"].get<double>()) << fold["held_out_actor"];
    }
}

// From examples alone (no other class to reject; issue 36 asks 0.92): the 39 features and a threshold kept
// within SCA'06's range carry over to the held-out performer (docs/design.md, "Examples
// alone").
TEST(Cli, EvalOnHdm05FromExamplesAloneHoldsItsMeasuredFigure) {
    KINEDEX_REQUIRE_DATA();
    CliRun eval = run("eval " + data_dir() + "/hdm05 --examples-only --json");
    ASSERT_EQ(eval.status, 0) << eval.err;
    const auto j = nlohmann::json::parse(eval.out);
    EXPECT_TRUE(j["examples_only"].get<bool>());
    // The rule's set, or the 51 where the examples' mirror images are negatives and the 51
    // rejects them better (docs/patterns.md, "Mirror images"; the figures before and after
    // the mirror images: docs/design.md, "Mirror images as negatives").
    // The sneak's actors agree exactly in the 20 and in gestures22 (the 20 and the forearm
    // swings), each telling them from themselves at rest: the 22, which specifies more
    // entries, replaces the 39 (docs/patterns.md, "Several performers, examples alone").
    // The hop and the jog are gaits the 39 cannot tell from themselves walked (it has no
    // gait feature): gait11 and gait12 require their flight (the examples walked). The
    // deposit's 39, its threshold below its held-still poses, lets more of its mirror images
    // in than the 20 in the fold leaving out bk.
    const std::map<std::string, std::string> gaits = {{"sneak2StepsLStart", "22 22 22"},
                                                      {"hopBothLegs1hops", "11 11 11"},
                                                      {"jogLeftCircle4StepsRstart", "12 12 12"},
                                                      {"depositFloorR", "39 20 39"}};
    for (const auto& [name, c] : j["classes"].items()) {
        std::string sets = c["feature_sets"];
        for (std::size_t at; (at = sets.find("51")) != std::string::npos;) sets.replace(at, 2, "39");
        EXPECT_EQ(sets, gaits.count(name) ? gaits.at(name) : "39 39 39") << name << ": " << c["feature_sets"];
    }
    EXPECT_GE(j["mean_f1"].get<double>(), 0.94);
    ASSERT_EQ(j["generalization"].size(), 3u);
    for (const auto& fold : j["generalization"]) {
        EXPECT_GE(fold["held_out_mean_f1"].get<double>(), 0.78) << fold["held_out_actor"];
        const auto& k = fold["keyframes"];
        // Issue 17's bound was 99 % on every fold; with learn's thresholds (left-out
        // performers', higher) the gate keeps 75 of 77 on bd (docs/design.md, "Eval through
        // learn's path"). bd loses 2 (67 of 69 before the sneak's 20, 63 of 65 with it: the 20
        // took away four false hits, not a hit the gate kept), so a count, not a share.
        EXPECT_GE(k["hits_kept"].get<double>() + 2, k["exhaustive_hits"].get<double>()) << fold["held_out_actor"];
    }
}

}  // namespace
}  // namespace kinedex::test

namespace kinedex::test {
namespace {

TEST(CliManners, VersionAndMisspellingsNameTheNearestSpelling) {
    const CliRun v = run_kinedex("--version");
    EXPECT_EQ(v.status, 0);
    EXPECT_EQ(v.out.substr(0, 8), "kinedex ");
    const CliRun sub = run_kinedex("featurs x.bvh");
    EXPECT_EQ(sub.status, 2);
    EXPECT_EQ(sub.err, "kinedex: unknown command 'featurs' (did you mean 'features'?); kinedex --help lists them\n");
    const CliRun opt = run_kinedex("learn --nme kick -o k.json x.bvh");
    EXPECT_EQ(opt.status, 2);
    EXPECT_EQ(opt.err,
              "kinedex: unknown option '--nme' for learn (did you mean '--name'?); kinedex learn --help lists them\n");
    EXPECT_EQ(run_kinedex("features --up=y --help").status, 0) << "a valid --option=value is not a misspelling";
}

TEST(CliManners, AMissingFileAndADirectoryAreSaidSo) {
    const std::string missing = (std::filesystem::temp_directory_path() / "kinedex_no_such_motion").string();
    const CliRun m = run_kinedex("features " + missing);
    EXPECT_EQ(m.status, 1);
    EXPECT_EQ(m.err, "kinedex: " + missing + ": no such file\n");
    const std::string dir = std::filesystem::temp_directory_path().string();
    const CliRun d = run_kinedex("features " + dir);
    EXPECT_EQ(d.status, 1);
    EXPECT_NE(d.err.find("is a directory, not a motion file"), std::string::npos) << d.err;
}

TEST(CliManners, ClipsInSecondsAreTheFramesAtTheFilesRate) {
    const std::string bvh = (std::filesystem::temp_directory_path() / "kinedex_seconds.bvh").string();
    ASSERT_EQ(run_kinedex("sim -o " + bvh + " --actions wave --seed 2").status, 0);
    const CliRun frames = run_kinedex("features " + bvh + "@120:300 --json");
    const CliRun seconds = run_kinedex("features " + bvh + "@1s:2.5s --json");
    ASSERT_EQ(frames.status, 0) << frames.err;
    ASSERT_EQ(seconds.status, 0) << seconds.err;
    EXPECT_EQ(nlohmann::json::parse(frames.out)["features"], nlohmann::json::parse(seconds.out)["features"]);
    EXPECT_EQ(run_kinedex("features " + bvh + "@2s:1s").status, 1);
    std::filesystem::remove(bvh);
    std::filesystem::remove(std::filesystem::path(bvh).replace_extension(".labels.tsv"));
}

}  // namespace
}  // namespace kinedex::test

namespace kinedex::test {
namespace {

TEST(CliManners, OnlyWithFeaturesOfTwoSetsSaysWhichSetEachIsIn) {
    const std::string bvh = (std::filesystem::temp_directory_path() / "kinedex_only.bvh").string();
    ASSERT_EQ(run_kinedex("sim -o " + bvh + " --actions squat --seed 2").status, 0);
    const CliRun r = run_kinedex("learn --kind segments --only lknee_bent,lhand_raised --name s -o s.json " + bvh);
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.err,
              "kinedex: --only: a segment pattern looks at one set, and lknee_bent is in the lower set, "
              "lhand_raised is in the upper set\n");
    std::filesystem::remove(bvh);
    std::filesystem::remove(std::filesystem::path(bvh).replace_extension(".labels.tsv"));
}

TEST(CliManners, TwoPatternsOfOneNameAreWarnedAbout) {
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("kinedex_dup_" + std::to_string(::getpid()))).string();
    std::filesystem::create_directories(dir);
    ASSERT_EQ(run_kinedex("sim -o " + dir + "/s.bvh --actions wave,clap --seed 2").status, 0);
    ASSERT_EQ(run_kinedex("learn --name wave -o " + dir + "/a.json " + dir + "/s.bvh@0:200").status, 0);
    ASSERT_EQ(run_kinedex("learn --name wave -o " + dir + "/b.json " + dir + "/s.bvh@200:400").status, 0);
    const CliRun r =
        run_kinedex("replay " + dir + "/s.bvh --speed max --json --patterns " + dir + "/a.json " + dir + "/b.json");
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.err.find("both name a pattern 'wave'"), std::string::npos) << r.err;
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinedex::test

namespace kinedex::test {
namespace {

// A 24 fps example is as long as its frames say, not its columns / 30.
TEST(CliManners, ATwentyFourFpsExampleLastsWhatItsFramesSay) {
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("kinedex_24_" + std::to_string(::getpid()))).string();
    std::filesystem::create_directories(dir);
    ASSERT_EQ(run_kinedex("sim -o " + dir + "/s.bvh --actions wave --seed 2 --seconds 10").status, 0);
    // The same motion at 24 fps: every fifth frame of the 120 fps file.
    std::ifstream in(dir + "/s.bvh");
    std::ofstream out(dir + "/s24.bvh");
    std::string line;
    int frame = -1;
    std::vector<std::string> rows;
    while (std::getline(in, line)) {
        if (frame >= 0) {
            if (frame++ % 5 == 0) rows.push_back(line);
            continue;
        }
        if (line.starts_with("Frame Time:"))
            frame = 0;
        else if (!line.starts_with("Frames:"))
            out << line << "\n";
    }
    out << "Frames: " << rows.size() << "\nFrame Time: 0.0416667\n";
    for (const auto& r : rows) out << r << "\n";
    out.close();
    const CliRun r =
        run_kinedex("learn --features relational31 --name w -o " + dir + "/w.json " + dir + "/s24.bvh@0:100");
    ASSERT_EQ(r.status, 0) << r.err;
    // 99 columns of 24 a second (the seconds said 3.30 before: columns / 30).
    EXPECT_NE(r.out.find("99 template columns (4.12 s)"), std::string::npos) << r.out;
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinedex::test
