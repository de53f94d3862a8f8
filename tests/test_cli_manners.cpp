// The command line's manners (issue 18): index --keep-going, progress on a terminal only,
// one ranking for search, eval on sim's labels, pattern-file type errors by name, and an
// AMC whose folder has several skeletons.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "kinedex/core/offline/text.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

namespace fs = std::filesystem;

// A folder of its own per test, removed at the end.
struct Folder {
    fs::path dir;
    explicit Folder(const std::string& name)
        : dir(fs::temp_directory_path() / ("kinedex_manners_" + name + "_" + std::to_string(::getpid()))) {
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    ~Folder() { fs::remove_all(dir); }
    std::string operator/(const std::string& f) const { return (dir / f).string(); }
};

void write(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
}

TEST(CliManners, IndexKeepGoingIndexesTheRestAndSaysWhatItSkipped) {
    Folder f("keep_going");
    ASSERT_EQ(run_kinedex("sim -o " + f / "a.bvh --seed 1 --seconds 5").status, 0);
    ASSERT_EQ(run_kinedex("sim -o " + f / "b.bvh --seed 2 --seconds 5").status, 0);
    write(f / "broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
    const std::string db = f / "lib.kdx";

    CliRun r = run_kinedex("index -o " + db + " " + f.dir.string());
    EXPECT_EQ(r.status, 1) << "without --keep-going a bad file stops the index";
    EXPECT_NE(r.err.find("broken.bvh"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(db));

    r = run_kinedex("index --keep-going --json -o " + db + " " + f.dir.string());
    EXPECT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["files"], 2);
    ASSERT_EQ(j["skipped"].size(), 1u);
    EXPECT_EQ(j["skipped"][0]["file"], f / "broken.bvh");
    EXPECT_NE(j["skipped"][0]["error"].get<std::string>().find("broken.bvh:"), std::string::npos)
        << "the reason names the file and line";
    EXPECT_EQ(nlohmann::json::parse(run_kinedex("info --json " + db).out)["files"], 2);

    r = run_kinedex("index --keep-going -o " + db + " " + f.dir.string());
    EXPECT_NE(r.out.find("skipped 1 file:"), std::string::npos) << r.out;
    r = run_kinedex("index --keep-going --strict -o " + db + " " + f.dir.string());
    EXPECT_EQ(r.status, 1) << "--strict: a skipped file fails the run (the index is still written)";
    EXPECT_EQ(run_kinedex("index --strict -o " + db + " " + f.dir.string()).status, 2) << "--strict needs --keep-going";
}

// `script` runs the command on a pseudo-terminal; its output is the terminal's.
std::string on_a_terminal(const std::string& args) {
    const std::string out = (fs::temp_directory_path() / ("kinedex_tty_" + std::to_string(::getpid()))).string();
    const std::string cmd = "KINEDEX_PROGRESS_DELAY=0 script -qec \"" + std::string(KINEDEX_BINARY) + " " + args +
                            "\" /dev/null > " + out + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(out);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    fs::remove(out);
    return text;
}

TEST(CliManners, ProgressShowsOnATerminalAndNowhereElse) {
    Folder f("progress");
    for (int s = 1; s <= 3; ++s)
        ASSERT_EQ(run_kinedex(fmt::format("sim -o {}/p{}.bvh --seed {} --seconds 20", f.dir.string(), s, s)).status, 0);
    const std::string db = f / "lib.kdx";
    EXPECT_NE(on_a_terminal("index -o " + db + " " + f.dir.string()).find("/3 files"), std::string::npos);
    EXPECT_NE(on_a_terminal("eval " + f.dir.string()).find("/3 folds"), std::string::npos);
    EXPECT_NE(on_a_terminal("learn --labels " + f / "p1.labels.tsv" + " --class wave --name w -o " + f / "w.json")
                  .find(" clips"),
              std::string::npos);
    // Not a terminal: nothing but the results (scripts parse them).
    const CliRun r = run_kinedex("index -o " + db + " " + f.dir.string());
    EXPECT_EQ(r.err, "");
}

TEST(CliManners, EvalTakesTheLabelsSimWrites) {
    Folder f("eval_sim");
    for (int s : {3, 9, 13})
        ASSERT_EQ(run_kinedex(fmt::format("sim -o {}/perf{}.bvh --seed {} --seconds 40", f.dir.string(), s, s)).status,
                  0);
    const CliRun r = run_kinedex("eval --json " + f.dir.string());
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["folds"], 3) << "each session an actor";
    EXPECT_GE(j["classes"].size(), 8u);
    EXPECT_GE(j["mean_f1"].get<double>(), 0.9) << "sim's performers differ little";
    // Per fold, the templates on their own training actors beside the held-out one.
    ASSERT_EQ(j["generalization"].size(), 3u);
    std::set<std::string> held;
    for (const auto& g : j["generalization"]) {
        held.insert(g["held_out_actor"].get<std::string>());
        EXPECT_GE(g["train_mean_f1"].get<double>(), 0.9) << g;
        EXPECT_GE(g["held_out_mean_f1"].get<double>(), 0.5) << g;
        EXPECT_LE(g["held_out_mean_f1"].get<double>(), 1.0) << g;
    }
    EXPECT_EQ(held.size(), 3u) << "each actor held out once";
    // Named explicitly, the same.
    const CliRun named = run_kinedex("eval --json " + f.dir.string() + " --labels " + f / "perf3.labels.tsv" +
                                     " --labels " + f / "perf9.labels.tsv");
    ASSERT_EQ(named.status, 0) << named.err;
    EXPECT_EQ(nlohmann::json::parse(named.out)["folds"], 2);
}

TEST(CliManners, SearchRanksTemplatesAndSegmentPatternsTogether) {
    Folder f("ranking");
    ASSERT_EQ(run_kinedex("sim -o " + f / "s.bvh --seed 3 --seconds 40").status, 0);
    ASSERT_EQ(run_kinedex("index -o " + f / "lib.kdx " + f / "s.bvh").status, 0);
    const std::string labels = f / "s.labels.tsv";
    ASSERT_EQ(run_kinedex("learn --labels " + labels + " --class squat --name squat -o " + f / "t.json").status, 0);
    ASSERT_EQ(run_kinedex("learn --kind segments --set lower --labels " + labels +
                          " --class squat --name squat_seg -o " + f / "sp.json")
                  .status,
              0);
    const CliRun r = run_kinedex("search --json " + f / "lib.kdx " + f / "t.json " + f / "sp.json");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto hits = nlohmann::json::parse(r.out)["hits"];
    std::ifstream sp_in(f / "sp.json");
    const auto sp = nlohmann::json::parse(sp_in);
    ASSERT_TRUE(sp.contains("duration_s")) << sp.dump();
    const double lo = sp["duration_s"][0], hi = sp["duration_s"][1], typical = std::sqrt(lo * hi);
    int templates = 0, segments = 0;
    double previous = -1;
    for (const auto& h : hits) {
        const double rank = h["rank"];
        EXPECT_GE(rank, previous) << "hits in rank order";
        previous = rank;
        if (h["pattern"] == "squat") {
            ++templates;
            EXPECT_LE(rank, 1.0);
            EXPECT_NEAR(rank,
                        h["score"].get<double>() /
                            nlohmann::json::parse(std::ifstream(f / "t.json"))["threshold"].get<double>(),
                        1e-4);
        } else {
            ++segments;
            // |log(d / typical)| / log(max / typical), d the hit's start-to-fire time.
            const double d = (h["fire"].get<double>() - h["start"].get<double>()) / 120.0;
            EXPECT_NEAR(rank, std::min(1.0, std::abs(std::log(d / typical)) / std::log(hi / typical)), 1e-4);
        }
    }
    EXPECT_GT(templates, 0);
    EXPECT_GT(segments, 0);
}

TEST(CliManners, APatternFileOfTheWrongTypeNamesTheFileAndTheField) {
    Folder f("pattern_type");
    ASSERT_EQ(run_kinedex("sim -o " + f / "s.bvh --seed 3 --seconds 10").status, 0);
    ASSERT_EQ(run_kinedex("learn --name w -o " + f / "w.json " + f / "s.bvh@0:200").status, 0);
    auto j = nlohmann::json::parse(std::ifstream(f / "w.json"));
    j["threshold"] = "low";
    write(f / "bad.json", j.dump());
    const CliRun r = run_kinedex("replay " + f / "s.bvh --patterns " + f / "bad.json");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find(f / "bad.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'threshold'"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << r.err;
}

TEST(CliManners, AnAmcBesideSeveralSkeletonsNoneItsOwnIsRefusedByName) {
    Folder f("asf");
    ASSERT_EQ(run_kinedex("sim -o " + f / "take.amc --seed 3 --seconds 5").status, 0);
    fs::copy_file(f / "take.asf", f / "alice.asf");
    fs::rename(f / "take.asf", f / "bob.asf");
    const CliRun r = run_kinedex("features " + f / "take.amc");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find(f / "take.amc"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("several .asf files in its folder and none is a prefix of its name (give one with --asf)"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(run_kinedex("features --asf " + f / "bob.asf " + f / "take.amc").status, 0);
}

TEST(CliManners, CountsReadAsEnglish) {
    Folder f("plurals");
    ASSERT_EQ(run_kinedex("sim -o " + f / "s.bvh --seed 3 --seconds 30").status, 0);
    ASSERT_EQ(
        run_kinedex("learn --labels " + f / "s.labels.tsv --class kick_left --name kick -o " + f / "kick.json").status,
        0);
    ASSERT_EQ(run_kinedex("learn --labels " + f / "s.labels.tsv --class wave --name wave -o " + f / "wave.json").status,
              0);
    ASSERT_EQ(run_kinedex("index -o " + f / "lib.kdx " + f / "s.bvh").status, 0);
    // The session has one kick_left and two waves (sim seed 3).
    EXPECT_EQ(run_kinedex("search " + f / "lib.kdx " + f / "kick.json").out.rfind("1 hit in ", 0), 0u);
    EXPECT_EQ(run_kinedex("search " + f / "lib.kdx " + f / "wave.json").out.rfind("2 hits in ", 0), 0u);
    EXPECT_NE(run_kinedex("replay " + f / "s.bvh --speed max --patterns " + f / "kick.json").out.find(": 1 pattern,"),
              std::string::npos);
    EXPECT_NE(run_kinedex("replay " + f / "s.bvh --speed max --patterns " + f / "kick.json " + f / "wave.json")
                  .out.find(": 2 patterns,"),
              std::string::npos);
}

TEST(CliManners, NegativeTakesOneClipPerFlag) {
    Folder f("negative");
    ASSERT_EQ(run_kinedex("sim -o " + f / "s.bvh --seed 3 --seconds 20").status, 0);
    // Before, the two example clips after --negative's clip were swallowed as negatives.
    const CliRun r = run_kinedex("learn --name w -o " + f / "w.json --negative " + f / "s.bvh@600:800 " +
                                 f / "s.bvh@0:200 " + f / "s.bvh@200:400");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(std::ifstream(f / "w.json"));
    EXPECT_EQ(j["examples"].size(), 2u) << r.out;
    EXPECT_EQ(r.err, "") << "several examples: no warning";
    EXPECT_EQ(j["feature_set"], "relational31") << "with negatives, the 31 (--features auto)";
    const CliRun one = run_kinedex("learn --name w -o " + f / "w1.json " + f / "s.bvh@0:200");
    EXPECT_NE(one.err.find("warning: 'w' is learned from one example"), std::string::npos) << one.err;
    // From examples alone: the 39, and a threshold no lower than the range's floor, said so.
    EXPECT_NE(one.out.find("(39 features)"), std::string::npos) << one.out;
    EXPECT_NE(one.out.find("threshold 0.040 (examples alone: kept within 0.04-0.08)"), std::string::npos) << one.out;
    EXPECT_EQ(nlohmann::json::parse(std::ifstream(f / "w1.json"))["feature_set"], "templates39");
}

// A folder among learn's clips is every motion file below it; with --labels, folders pick
// the labelled clips below them.
TEST(CliManners, LearnTakesFolders) {
    Folder f("learn_folders");
    fs::create_directories(f.dir / "ex");
    fs::create_directories(f.dir / "one");
    fs::create_directories(f.dir / "empty");
    ASSERT_EQ(run_kinedex("sim -o " + f / "ex/a.bvh --seed 1 --seconds 4 --actions squat").status, 0);
    ASSERT_EQ(run_kinedex("sim -o " + f / "ex/b.bvh --seed 2 --seconds 4 --actions squat").status, 0);
    ASSERT_EQ(run_kinedex("sim -o " + f / "one/s.bvh --seed 3 --seconds 30").status, 0);

    CliRun r = run_kinedex("learn --name w -o " + f / "w.json " + f / "ex");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto examples = nlohmann::json::parse(read_file(f / "w.json"))["examples"];
    EXPECT_EQ(examples, nlohmann::json::array({f / "ex/a.bvh", f / "ex/b.bvh"}));

    r = run_kinedex("learn --name q -o " + f / "q.json " + f / "one --labels " + f / "one/s.labels.tsv --class squat");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto picked = nlohmann::json::parse(read_file(f / "q.json"));
    ASSERT_FALSE(picked["examples"].empty());
    for (const auto& e : picked["examples"]) EXPECT_EQ(e.get<std::string>().rfind(f / "one/s.bvh@", 0), 0u) << e;

    r = run_kinedex("learn --name q -o " + f / "q2.json " + f / "ex --labels " + f / "one/s.labels.tsv --class squat");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("below the folders given"), std::string::npos) << r.err;
    r = run_kinedex("learn --name e -o " + f / "e.json " + f / "empty");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("no motion files"), std::string::npos) << r.err;
}

// --threshold sets a template's threshold, --sensitivity scales the learned one; neither is
// a segment pattern's, and the two exclude each other.
TEST(CliManners, ThresholdAndSensitivityOverrideTheLearnedThreshold) {
    Folder f("threshold");
    ASSERT_EQ(run_kinedex("sim -o " + f / "s.bvh --seed 3 --seconds 20").status, 0);
    const std::string examples = f / "s.bvh@0:200 " + f / "s.bvh@200:400 --negative " + f / "s.bvh@600:800";
    auto threshold_of = [&](const std::string& file) {
        return nlohmann::json::parse(read_file(f / file))["threshold"].get<double>();
    };
    ASSERT_EQ(run_kinedex("learn --name w -o " + f / "learned.json " + examples).status, 0);
    const double learned = threshold_of("learned.json");
    ASSERT_GT(learned, 0);

    CliRun r = run_kinedex("learn --name w --threshold 0.125 -o " + f / "given.json " + examples);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_DOUBLE_EQ(threshold_of("given.json"), 0.125);
    EXPECT_NE(r.out.find("threshold 0.125 (--threshold; learned"), std::string::npos) << r.out;

    ASSERT_EQ(run_kinedex("learn --name w --sensitivity 1.5 -o " + f / "loose.json " + examples).status, 0);
    EXPECT_NEAR(threshold_of("loose.json"), learned * 1.5, 1e-6);

    r = run_kinedex("learn --name w --threshold 0.1 --sensitivity 2 -o " + f / "both.json " + examples);
    EXPECT_EQ(r.status, 2) << "the two exclude each other";
    r = run_kinedex("learn --kind segments --set lower --name w --threshold 0.1 -o " + f / "seg.json " + examples);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("segment pattern"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(f / "seg.json"));
}

}  // namespace
}  // namespace kinedex::test
