// Parsers and features on the real recordings of ../shared/data (skipped when absent).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/segmentation.hpp"
#include "kinedex/core/offline/text.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

std::vector<std::vector<std::string>> read_tsv(const std::string& path) {
    std::ifstream in(path);
    std::vector<std::vector<std::string>> rows;
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::vector<std::string> cols;
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, '\t')) cols.push_back(c);
        rows.push_back(cols);
    }
    return rows;
}

// Longest run of frames in which every listed feature holds.
int longest_run(const std::vector<FrameCodes>& codes, std::initializer_list<const char*> features) {
    int best = 0, run = 0;
    for (const auto& c : codes) {
        bool all = true;
        for (const char* f : features) all = all && bit(c, f);
        run = all ? run + 1 : 0;
        best = std::max(best, run);
    }
    return best;
}

TEST(RealData, EveryHdm05AndCmuFileParsesAndMaps) {
    KINEDEX_REQUIRE_DATA();
    auto files = expand_motion_paths({data_dir() + "/hdm05", data_dir() + "/cmu"});
    ASSERT_GE(files.size(), 190u);
    std::array<std::size_t, kSetCount> segments{};
    std::size_t frames = 0;
    for (const auto& f : files) {
        LoadedMotion lm;
        ASSERT_NO_THROW(lm = load_motion(f)) << f;
        auto codes = compute_features(lm.poses, lm.units);
        frames += codes.size();
        for (int s = 0; s < kSetCount; ++s) segments[s] += segment(codes, static_cast<FeatureSet>(s)).size();
    }
    std::cout << "segments per frame over " << files.size() << " files, " << frames << " frames:";
    for (int s = 0; s < kSetCount; ++s) {
        double ratio = static_cast<double>(segments[s]) / frames;
        std::cout << " " << kSetNames[s] << " " << 100 * ratio << " %";
        EXPECT_GT(ratio, 0.005);
        EXPECT_LT(ratio, 0.15);
    }
    std::cout << "\n";
}

// AMC frames that repeat the first frame's form take a one-pass reader; the same text with
// a blank at the start of every line takes the general line-by-line path throughout. Both
// must give the same values, bit for bit, on every real AMC file; and an error deep in a
// file is still reported at its line.
TEST(RealData, AmcRepeatedFramesReadAsTheGeneralPath) {
    KINEDEX_REQUIRE_DATA();
    std::size_t files = 0;
    for (const auto& f : expand_motion_paths({data_dir() + "/hdm05", data_dir() + "/cmu"})) {
        if (f.size() < 4 || lower(f.substr(f.size() - 4)) != ".amc") continue;  // one is .AMC
        const Skeleton sk = read_asf(find_asf_for(f));
        const std::string text = read_file(f);
        std::string indented;
        indented.reserve(text.size() + text.size() / 16);
        for (char c : text) {
            indented += c;
            if (c == '\n') indented += ' ';
        }
        const Motion fast = parse_amc(f, text, sk), general = parse_amc(f, indented, sk);
        ASSERT_EQ(fast.frames, general.frames) << f;
        ASSERT_TRUE(fast.channels == general.channels) << f;
        ++files;
        if (files == 1) {  // a bad value in the last frame: the message names its line
            const std::size_t last = text.rfind("\nroot ");
            ASSERT_NE(last, std::string::npos);
            std::string bad = text;
            bad.replace(last + 6, 1, "x");
            const auto line = 2 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(last), '\n');
            try {
                parse_amc(f, bad, sk);
                ADD_FAILURE() << "a bad number was accepted";
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find(":" + std::to_string(line) + ":"), std::string::npos)
                    << e.what() << " (line " << line << ")";
            }
        }
    }
    EXPECT_GE(files, 190u);
}

// BVH frame lines are read in one pass unless a line is not plain; the same values must come
// out with CR LF or lone CR line ends, blanks around the values and blank lines between
// frames (where the line reader takes over), and an error names its line either way.
TEST(RealData, BvhFrameLinesReadTheSameWhateverTheirLayout) {
    KINEDEX_REQUIRE_DATA();
    std::size_t files = 0;
    for (const auto& f : expand_motion_paths({data_dir() + "/cmu", data_dir() + "/bvh-zoo"})) {
        if (lower(f.substr(f.size() - 4)) != ".bvh") continue;
        const std::string text = read_file(f);
        Motion plain;
        try {
            plain = parse_bvh(f, text);
        } catch (const InputError&) {
            continue;  // the zoo's refused files
        }
        const std::size_t motion = text.find("Frame Time");
        ASSERT_NE(motion, std::string::npos) << f;
        const char sep = text.find('\n') == std::string::npos ? '\r' : '\n';  // some files end lines with CR alone
        const std::size_t frames_at = text.find(sep, motion) + 1;
        {  // against strtod, line by line: within a float's rounding
            std::vector<char> rotation(static_cast<std::size_t>(plain.skeleton.channel_count), 0);
            for (const auto& n : plain.skeleton.nodes)
                for (const auto& r : n.rotation) rotation[static_cast<std::size_t>(r.channel)] = 1;
            std::istringstream lines(text.substr(frames_at));
            std::string line;
            std::size_t value = 0, worse = 0;
            while (std::getline(lines, line, sep)) {
                const char* p = line.c_str();
                for (char* end; value < plain.channels.size(); p = end, ++value) {
                    const double x = std::strtod(p, &end);
                    if (end == p) break;
                    const std::size_t c = value % rotation.size();
                    const double want = rotation[c] ? x * std::numbers::pi / 180.0 : x;
                    worse += std::abs(plain.channels[value] - want) > 1e-6 * std::max(1.0, std::abs(want));
                }
            }
            EXPECT_EQ(value, plain.channels.size()) << f;
            EXPECT_EQ(worse, 0u) << f;
        }
        // Every frame line rewritten: `ending` for its line end, blanks around, and every
        // third frame followed by a blank line.
        auto relaid = [&](const std::string& ending, bool blank_lines) {
            std::string out = text.substr(0, frames_at);
            std::size_t at = frames_at, n = 0;
            while (at < text.size()) {
                std::size_t end = text.find(sep, at);
                if (end == std::string::npos) end = text.size();
                std::string line = text.substr(at, end - at);
                if (!line.empty() && line.back() == '\r') line.pop_back();
                out += " \t" + line + "  " + ending;
                if (blank_lines && ++n % 3 == 0) out += " " + ending;
                at = end + 1;
            }
            return out;
        };
        for (const auto& [ending, blanks] :
             {std::pair{std::string("\r\n"), false}, {std::string("\r"), false}, {std::string("\n"), true}}) {
            const Motion other = parse_bvh(f, relaid(ending, blanks));
            ASSERT_EQ(other.frames, plain.frames) << f;
            ASSERT_TRUE(other.channels == plain.channels) << f;
        }
        if (files++ == 0) {  // a bad value in the last frame: the message names its line
            std::string bad = text;
            while (!bad.empty() && (bad.back() == '\n' || bad.back() == '\r')) bad.pop_back();
            const std::size_t last = bad.rfind(sep) + 1;
            const auto line = 1 + std::count(bad.begin(), bad.begin() + static_cast<std::ptrdiff_t>(last), sep);
            bad[bad.find_first_not_of(" \t", last)] = 'x';
            try {
                parse_bvh(f, bad);
                ADD_FAILURE() << "a bad number was accepted";
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find(":" + std::to_string(line) + ":"), std::string::npos)
                    << e.what() << " (line " << line << ")";
            }
        }
    }
    EXPECT_GE(files, 8u);
}

TEST(RealData, BvhZooMapsOrRefusesAsIndexed) {
    KINEDEX_REQUIRE_DATA();
    const std::string zoo = data_dir() + "/bvh-zoo/";
    auto rows = read_tsv(zoo + "INDEX.tsv");
    ASSERT_GE(rows.size(), 19u);
    for (const auto& r : rows) {
        const std::string path = zoo + r[0], expect = r[2];
        std::string error;
        LoadedMotion lm;
        try {
            lm = load_motion(path);
        } catch (const InputError& e) {
            error = e.what();
        }
        if (expect == "map") {
            ASSERT_EQ(error, "") << path;
            // Sensible: upright (head above both ankles by a femur) in most frames.
            int upright = 0;
            for (int f = 0; f < lm.poses.frames; ++f) {
                const Vec3* p = lm.poses.frame(f);
                upright += p[head].y > std::max(p[lankle].y, p[rankle].y) + lm.units.femur_l;
            }
            EXPECT_GE(upright, lm.poses.frames / 2) << path;
            EXPECT_NEAR(lm.units.femur_l / lm.units.femur_r, 1.0, 0.1) << path;
            EXPECT_GT(lm.units.shoulder_width, lm.units.hip_width * 0.8) << path;
        } else if (expect == "refuse") {
            EXPECT_EQ(error.rfind(path + ": cannot map the rig", 0), 0u) << "refused, naming the file: " << error;
            EXPECT_NE(error.find("missing "), std::string::npos) << error;
        } else {  // either: it maps, or it is refused cleanly with the file named
            EXPECT_TRUE(error.empty() || error.rfind(path + ":", 0) == 0) << error;
        }
    }
}

struct ClassCheck {
    const char* cls;
    std::initializer_list<const char*> features;
    int min_frames;
};

TEST(RealData, Hdm05ClassesShowTheirPlainFeatures) {
    KINEDEX_REQUIRE_DATA();
    auto rows = read_tsv(data_dir() + "/hdm05/labels.tsv");
    const ClassCheck checks[] = {
        {"squat1Reps", {"rknee_bent", "lknee_bent"}, 12},
        // Hops: both feet fast together (a raised foot is measured against the root, so
        // straight-legged hops stay below it).
        {"hopBothLegs1hops", {"rfoot_fast", "lfoot_fast"}, 6},
        {"kickLFront1Reps", {"lfoot_raised", "lfoot_fast"}, 3},
        {"grabHighR", {"rhand_raised"}, 12},
    };
    for (const auto& check : checks) {
        int clips = 0, shown = 0;
        for (const auto& r : rows) {
            if (r[4] != check.cls) continue;
            ++clips;
            LoadedMotion lm = load_motion(data_dir() + "/hdm05/" + r[0]);
            int run = longest_run(compute_features(lm.poses, lm.units), check.features);
            if (run >= check.min_frames)
                ++shown;
            else
                std::cout << check.cls << ": " << r[0] << " longest run " << run << "\n";
        }
        ASSERT_GT(clips, 5) << check.cls;
        EXPECT_EQ(shown, clips) << check.cls << ": " << shown << " of " << clips << " clips";
    }
}

}  // namespace
}  // namespace kinedex::test
