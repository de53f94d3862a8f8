// kinedex eval through learn's path, on sim sessions (each an actor): the same table on one
// thread and on two; and learn's one line on what it chose, with performers from folders.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

std::filesystem::path sim_sessions(const std::string& name) {
    const std::filesystem::path dir = scratch_dir(name);
    for (int s : {3, 9, 13}) {
        const CliRun r = run_kinedex(fmt::format("sim -o {}/perf{}.bvh --seed {} --seconds 30", dir.string(), s, s));
        EXPECT_EQ(r.status, 0) << r.err;
    }
    return dir;
}

TEST(Eval, TheTableIsTheSameOnOneThreadAndOnTwo) {
    const std::filesystem::path dir = sim_sessions("eval_threads");
    const CliRun one = run_kinedex("eval --json --threads 1 " + dir.string());
    const CliRun two = run_kinedex("eval --json --threads 2 " + dir.string());
    ASSERT_EQ(one.status, 0) << one.err;
    ASSERT_EQ(two.status, 0) << two.err;
    auto a = nlohmann::json::parse(one.out), b = nlohmann::json::parse(two.out);
    a.erase("seconds"), b.erase("seconds");  // work timed, not results
    EXPECT_EQ(a, b);
    EXPECT_GE(a["classes"].size(), 8u);
    // What learn chose, per class and fold, with its reason.
    for (const auto& [name, c] : a["classes"].items()) {
        ASSERT_EQ(c["learn_choices"].size(), 3u) << name;
        EXPECT_NE(c["learn_choices"][0].get<std::string>().find("each of 2 performers left out in turn"),
                  std::string::npos)
            << c["learn_choices"][0];
    }
    const CliRun text1 = run_kinedex("eval --threads 1 " + dir.string());
    const CliRun text2 = run_kinedex("eval --threads 2 " + dir.string());
    auto without_times = [](std::string t) { return t.substr(0, t.find("  time (work")); };
    EXPECT_EQ(without_times(text1.out), without_times(text2.out));
    EXPECT_EQ(run_kinedex("eval --threads 0 " + dir.string()).status, 2) << "at least one thread";
}

// --class evaluates the classes named alone, with the figures they have in the whole table
// (the other classes' clips still negatives and searched); an unknown class is refused.
TEST(Eval, OneClassAloneHasTheFiguresItHasInTheWholeTable) {
    const std::filesystem::path dir = sim_sessions("eval_one_class");
    const CliRun all = run_kinedex("eval --json --no-beside " + dir.string());
    ASSERT_EQ(all.status, 0) << all.err;
    const auto whole = nlohmann::json::parse(all.out);
    const std::string cls = whole["classes"].begin().key();
    const CliRun one = run_kinedex("eval --json --no-beside --class " + cls + " " + dir.string());
    ASSERT_EQ(one.status, 0) << one.err;
    const auto alone = nlohmann::json::parse(one.out);
    ASSERT_EQ(alone["classes"].size(), 1u);
    EXPECT_EQ(alone["classes"][cls], whole["classes"][cls]);
    EXPECT_FALSE(whole.contains("dtw_mean_f1")) << "--no-beside leaves the peer out";
    const CliRun bad = run_kinedex("eval --class no-such-class " + dir.string());
    EXPECT_NE(bad.status, 0);
    EXPECT_NE(bad.err.find("--class no-such-class"), std::string::npos) << bad.err;
}

// Two folders of examples are two performers: learn leaves each out in turn and says so.
TEST(Eval, LearnFromFoldersOfPerformersSaysWhatItChose) {
    const std::filesystem::path dir = scratch_dir("learn_performers");
    std::filesystem::create_directories(dir / "ann");
    std::filesystem::create_directories(dir / "bob");
    for (const auto& [who, seed] : {std::pair{"ann", 1}, std::pair{"bob", 2}})
        ASSERT_EQ(run_kinedex(
                      fmt::format("sim -o {}/{}/s.bvh --seed {} --seconds 4 --actions squat", dir.string(), who, seed))
                      .status,
                  0);
    const CliRun r = run_kinedex("learn --name squat -o " + (dir / "p.json").string() + " " + (dir / "ann").string() +
                                 " " + (dir / "bob").string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("leave-one-performer-out distances of the examples:"), std::string::npos) << r.out;
    // Sim's two performers' squats agree exactly (within kExactMatchDistance) in the 31, and
    // lie far from themselves at rest: the 31 replaces the rule's 39 (examples_alone_choice.hpp).
    EXPECT_NE(r.out.find("\nchosen: 31 by the rule for examples alone (every performer left out agrees exactly in "
                         "the 31"),
              std::string::npos)
        << r.out;
    // One folder: one performer, the rule.
    const CliRun one = run_kinedex("learn --name squat -o " + (dir / "q.json").string() + " " + (dir / "ann").string());
    ASSERT_EQ(one.status, 0) << one.err;
    EXPECT_NE(one.out.find("\nchosen: one performer: 39 by the rule"), std::string::npos) << one.out;
    // Two folders and a file of no performer's: the file is in every inner template and never
    // left out, and the two performers are still left out in turn (their distances, mirror
    // images and held-still poses compared example for example: asserted in checked builds).
    ASSERT_EQ(run_kinedex(fmt::format("sim -o {}/carl.bvh --seed 3 --seconds 4 --actions squat", dir.string())).status,
              0);
    const CliRun mixed =
        run_kinedex("learn --name squat -o " + (dir / "m.json").string() + " " + (dir / "ann").string() + " " +
                    (dir / "bob").string() + " " + (dir / "carl.bvh").string());
    ASSERT_EQ(mixed.status, 0) << mixed.err;
    EXPECT_NE(mixed.out.find("from 2 performers' examples"), std::string::npos) << mixed.out;
}

}  // namespace
}  // namespace kinedex::test
