// A large BVH's frame lines read in two pieces at once (core cuts, the caller's threads
// run) against the one-pass reader: the same channels bit for bit, whatever the line ends,
// blank lines and trailing text, and for a bad file the same error, naming the same line.
#include <gtest/gtest.h>

#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/drivers/run_jobs.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

// The jobs on threads, as the command line runs them.
constexpr auto run_on_threads = drivers::run_jobs_on_threads;

// A sim session as BVH: well over the megabyte from which the reader splits.
const std::string& sim_text() {
    static const std::string text = [] {
        const sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 25, 4));
        return format_bvh(s.motion);
    }();
    return text;
}

// The text with every frame line's end replaced by `ending`.
std::string with_line_ends(const std::string& text, const std::string& ending) {
    std::string out;
    for (char c : text) c == '\n' ? out += ending : out += c;
    return out;
}

std::size_t frames_start(const std::string& text) {
    return text.find('\n', text.find("Frame Time")) + 1;
}

// The text with the line end at `where` (a fraction of the frame lines) a lone CR.
std::string with_lone_cr(std::string text, double where) {
    const std::size_t at = frames_start(text);
    text[text.find('\n', at + static_cast<std::size_t>(where * static_cast<double>(text.size() - at)))] = '\r';
    return text;
}

std::string error_of(const std::string& text, const RunJobs& jobs) {
    try {
        parse_bvh("t.bvh", text, jobs);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// The two-piece read itself (not the one-pass reader it falls back to) gives the one-pass
// result.
void expect_two_pieces_as_one_pass(const std::string& text) {
    const Motion one = parse_bvh("t.bvh", text);
    const std::optional<Motion> two = parse_bvh_in_two_pieces("t.bvh", text, run_on_threads);
    ASSERT_TRUE(two.has_value()) << "declined a file of plain frame lines";
    EXPECT_EQ(two->frames, one.frames);
    EXPECT_EQ(two->fps, one.fps);
    EXPECT_EQ(two->skeleton.channel_count, one.skeleton.channel_count);
    EXPECT_TRUE(two->channels == one.channels);
    EXPECT_TRUE(parse_bvh("t.bvh", text, run_on_threads).channels == one.channels);
}

TEST(BvhPieces, TwoPiecesEqualOnePass) {
    ASSERT_GT(sim_text().size(), 1u << 20);  // parse_bvh splits from a megabyte
    expect_two_pieces_as_one_pass(sim_text());
    expect_two_pieces_as_one_pass(with_line_ends(sim_text(), "\r\n"));
    std::string no_final_end = sim_text();
    while (no_final_end.back() == '\n') no_final_end.pop_back();
    expect_two_pieces_as_one_pass(no_final_end);
    expect_two_pieces_as_one_pass(sim_text() + "\n \n\t\n");
    // A lone CR ending a line of the second piece.
    expect_two_pieces_as_one_pass(with_lone_cr(sim_text(), 0.9));
    // Three frames: two in the first piece (cut past the middle), one in the second.
    const sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 1, 2));
    Motion three = s.motion;
    three.frames = 3;
    three.channels.resize(3 * static_cast<std::size_t>(three.skeleton.channel_count));
    expect_two_pieces_as_one_pass(format_bvh(three));
}

// Layouts the two-piece read declines, which parse_bvh then reads in one pass: the same
// result.
TEST(BvhPieces, OtherLayoutsAreDeclinedAndReadTheSame) {
    const std::string& text = sim_text();
    const std::size_t at = frames_start(text), middle = text.find('\n', at + (text.size() - at) / 2) + 1;
    // (Built by concatenation: GCC 12 warns falsely about std::string::insert.)
    auto inserted = [&](std::size_t p, const char* what) { return text.substr(0, p) + what + text.substr(p); };
    const std::string blank_early = inserted(text.find('\n', at) + 1, "  \n"),
                      blank_late = inserted(text.find('\n', middle) + 1, "\n");
    // (A lone CR in the first piece: its LFs would no longer count its frames.)
    for (const std::string& t : {with_line_ends(text, "\r"), blank_early, blank_late, with_lone_cr(text, 0.1)}) {
        EXPECT_FALSE(parse_bvh_in_two_pieces("t.bvh", t, run_on_threads).has_value());
        EXPECT_TRUE(parse_bvh("t.bvh", t, run_on_threads).channels == parse_bvh("t.bvh", t).channels);
    }
}

TEST(BvhPieces, ABadFileGivesTheOnePassError) {
    const std::string& text = sim_text();
    const std::size_t at = frames_start(text);
    std::vector<std::string> bad;
    bad.push_back(text);  // a bad value in the first frame
    bad.back()[at] = 'x';
    bad.push_back(text);  // and in the last
    bad.back()[bad.back().rfind('\n', bad.back().size() - 2) + 1] = 'x';
    bad.push_back(text + text.substr(text.rfind('\n', text.size() - 2) + 1));  // a frame too many
    bad.push_back(text.substr(0, text.rfind('\n', text.size() - 2) + 1));      // one too few
    // A value missing in a frame past the middle.
    const std::size_t late = text.find('\n', at + (text.size() - at) * 3 / 4), blank = text.rfind(' ', late);
    const std::string short_line = text.substr(0, blank) + text.substr(late);
    bad.push_back(short_line);
    for (const std::string& t : bad) {
        EXPECT_FALSE(parse_bvh_in_two_pieces("t.bvh", t, run_on_threads).has_value());
        const std::string one = error_of(t, {});
        EXPECT_FALSE(one.empty());
        EXPECT_EQ(error_of(t, run_on_threads), one);
    }
}

// A real exporter's numbers (CMU), its frame lines repeated past a megabyte.
TEST(BvhPieces, RealFileRepeatedReadsTheSame) {
    KINEDEX_REQUIRE_DATA();
    const std::string text = read_file(data_dir() + "/cmu/131_02.bvh");
    const Motion plain = parse_bvh("131_02.bvh", text);
    const std::size_t frames_key = text.find("Frames:"), at = frames_start(text);
    const std::string lines = text.substr(at);
    std::string big = text.substr(0, frames_key) + "Frames: " + std::to_string(plain.frames * 4) + "\n" +
                      text.substr(text.find("Frame Time"), at - text.find("Frame Time"));
    for (int k = 0; k < 4; ++k) big += lines;
    ASSERT_GT(big.size(), 1u << 20);
    expect_two_pieces_as_one_pass(big);
}

}  // namespace
}  // namespace kinedex::test
