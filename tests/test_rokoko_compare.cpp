// The simdjson decoder of Rokoko Studio's JSON against the nlohmann-json SAX decoder it
// replaces, while both exist: real clips of ../shared/data sent as Studio streams them read
// back bit for bit the same (poses, names, counters, the other actors heard), and the same
// datagrams cut short or with bytes changed are refused alike.
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/drivers/rokoko_decoder.hpp"
#include "kinedex/drivers/rokoko_sax_decoder.hpp"
#include "kinedex/sim/rokoko_performer.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using Bytes = std::vector<std::uint8_t>;

struct Heard final : drivers::RokokoDecoder::Listener {
    std::vector<drivers::RokokoPose> poses;
    std::vector<std::string> others;
    void pose(const drivers::RokokoPose& p) override { poses.push_back(p); }
    void other_actor(const char* name) override { others.emplace_back(name); }
};

template <class T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

void expect_same_pose(const drivers::RokokoPose& want, const drivers::RokokoPose& got) {
    EXPECT_STREQ(want.name.data(), got.name.data());
    EXPECT_TRUE(same_bits(want.timestamp, got.timestamp));
    EXPECT_TRUE(same_bits(want.fps, got.fps));
    EXPECT_EQ(want.packet, got.packet);
    EXPECT_EQ(want.present, got.present);
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        if (!want.present[b]) continue;
        EXPECT_TRUE(same_bits(want.bones[b].p, got.bones[b].p)) << drivers::kRokokoJointOfBone[b];
        EXPECT_TRUE(same_bits(want.bones[b].q, got.bones[b].q)) << drivers::kRokokoJointOfBone[b];
    }
}

std::vector<std::int64_t> counts(const drivers::RokokoCounters& c) {
    return {c.datagrams,  c.frames,        c.oversized,     c.compressed,     c.not_json,
            c.truncated,  c.too_deep,      c.wrong_version, c.missing_fields, c.missing_joints,
            c.bad_values, c.without_actor, c.other_actors};
}

// Real clips (HDM05's AMC, CMU's BVH); 240 frames of each are sent.
std::vector<sim::RokokoPerformer> real_performers() {
    std::vector<sim::RokokoPerformer> out;
    for (const char* folder : {"hdm05", "cmu"}) {
        const std::vector<std::string> paths = expand_motion_paths({data_dir() + "/" + folder});
        for (std::size_t k = 0; k < paths.size() && k < 2; ++k) {
            const Motion m = read_motion(paths[k]);
            const RigMap rig = map_rig(m.skeleton, m.path);
            out.emplace_back(sim::VmcPerformer(m, rig, is_z_up(m, rig, UpAxis::automatic)));
        }
    }
    return out;
}

std::vector<Bytes> datagrams_of(const sim::RokokoPerformer& a, const sim::RokokoPerformer& b) {
    std::vector<Bytes> out;
    for (int i = 0; i < a.frames() && i < 240; ++i)
        out.push_back(sim::rokoko_datagram(
            {{"Other", &b.frame(i % b.frames()), b.hip_height()}, {"Performer", &a.frame(i), a.hip_height()}},
            10 + i / a.fps(), a.fps()));
    return out;
}

TEST(RokokoCompare, RealClipsSentReadBackBitForBitAsTheSaxDecoderReadThem) {
    KINEDEX_REQUIRE_DATA();
    const std::vector<sim::RokokoPerformer> performers = real_performers();
    ASSERT_GE(performers.size(), 2u);
    for (std::size_t k = 0; k < performers.size(); ++k) {
        const std::vector<Bytes> datagrams = datagrams_of(performers[k], performers[(k + 1) % performers.size()]);
        for (const char* actor : {"Performer", "", "Other"}) {
            Heard old_heard, new_heard, also_heard;
            drivers::RokokoSaxDecoder old_decoder(old_heard, actor);
            drivers::RokokoDecoder new_decoder(new_heard, actor);
            // The other actor read from the same parse, as a decoder of its own reads it.
            Heard other_old, other_new;
            drivers::RokokoSaxDecoder other_decoder(other_old, "Other");
            new_decoder.also_follow(other_new, "Other");
            for (const Bytes& d : datagrams) {
                const Fault a = old_decoder.feed(d), b = new_decoder.feed(d);
                other_decoder.feed(d);
                ASSERT_EQ(a.failed(), b.failed()) << b.reason() << " " << b.field();
            }
            EXPECT_EQ(counts(old_decoder.counters()), counts(new_decoder.counters()));
            EXPECT_STREQ(old_decoder.actor(), new_decoder.actor());
            EXPECT_EQ(old_heard.others, new_heard.others);
            ASSERT_EQ(old_heard.poses.size(), datagrams.size());
            ASSERT_EQ(new_heard.poses.size(), datagrams.size());
            ASSERT_EQ(other_old.poses.size(), datagrams.size());
            for (std::size_t i = 0; i < datagrams.size(); ++i) expect_same_pose(old_heard.poses[i], new_heard.poses[i]);
            ASSERT_EQ(other_new.poses.size(), other_old.poses.size());
            for (std::size_t i = 0; i < other_old.poses.size(); ++i) {
                drivers::RokokoPose want = other_old.poses[i];
                want.packet = other_new.poses[i].packet;  // the leader's count of datagrams, not its own
                expect_same_pose(want, other_new.poses[i]);
            }
        }
    }
}

// The fault a datagram alone gets from each decoder, and the counters it leaves.
struct Refusal {
    bool failed;
    std::string reason, field, part;
    std::vector<std::int64_t> counters;
    std::size_t offset;
    bool operator==(const Refusal& o) const {
        return failed == o.failed && reason == o.reason && field == o.field && part == o.part && counters == o.counters;
    }
};
template <class Decoder>
Refusal refusal(const Bytes& d) {
    Heard heard;
    Decoder decoder(heard, "Performer");
    const Fault f = decoder.feed(d);
    return {f.failed(), f.reason(), f.field(), f.part(), counts(decoder.counters()), f.offset()};
}

// Every way a datagram is refused: cut short anywhere, and with a byte changed to one of
// JSON's own (a bracket, a quote, a digit, a letter, a backslash, a control character).
TEST(RokokoCompare, DatagramsCutOrChangedAreRefusedAsTheSaxDecoderRefusedThem) {
    KINEDEX_REQUIRE_DATA();
    const std::vector<sim::RokokoPerformer> performers = real_performers();
    ASSERT_FALSE(performers.empty());
    const std::vector<Bytes> datagrams = datagrams_of(performers[0], performers.back());
    std::mt19937 random(7);
    const std::string bytes = std::string("{}[],:\"0123456789.-+eEtrufalsn \\x\x01\xff");
    int tried = 0, differ = 0;
    auto compare = [&](const Bytes& d, const std::string& what) {
        ++tried;
        const Refusal a = refusal<drivers::RokokoSaxDecoder>(d), b = refusal<drivers::RokokoDecoder>(d);
        if (a == b && (a.reason != "truncated" || a.offset == b.offset)) return;
        if (++differ > 10) return;
        ADD_FAILURE() << what << ": SAX " << a.reason << " (" << a.field << " " << a.part << ") at " << a.offset
                      << ", simdjson " << b.reason << " (" << b.field << " " << b.part << ") at " << b.offset << "\n"
                      << std::string(d.begin(), d.end()).substr(a.offset > 80 ? a.offset - 80 : 0, 160);
    };
    for (std::size_t i = 0; i < datagrams.size(); i += 29) {
        const Bytes& d = datagrams[i];
        for (std::size_t n = 0; n < d.size(); n += 1 + random() % 97)
            compare(Bytes(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(n)), "cut at " + std::to_string(n));
        for (int k = 0; k < 120; ++k) {
            Bytes changed = d;
            const std::size_t at = random() % d.size();
            changed[at] = static_cast<std::uint8_t>(bytes[random() % bytes.size()]);
            compare(changed, "byte " + std::to_string(at) + " changed");
        }
    }
    // Written by hand: numbers at JSON's edges, escapes in keys and names, nesting, blanks.
    const std::string d0(datagrams[0].begin(), datagrams[0].end());
    auto replaced = [&](const std::string& from, const std::string& to) {
        std::string t = d0;
        const std::size_t at = t.rfind(from);  // in the followed actor (the last)
        if (at != std::string::npos) t.replace(at, from.size(), to);
        return Bytes(t.begin(), t.end());
    };
    const std::string hip_x = "\"hip\":{\"position\":{\"x\":";
    for (const std::string x : {"-0",
                                "0",
                                "-0.0",
                                "1e400",
                                "-1e400",
                                "1e-400",
                                "-1e-400",
                                "123456789012345678901234567890",
                                "-9223372036854775809",
                                "18446744073709551616",
                                "1E2",
                                "0.1e+1",
                                "01",
                                "1.",
                                "-",
                                ".5",
                                "+1",
                                "1e",
                                "nul",
                                "true",
                                "null",
                                "\"1\"",
                                "[1]",
                                "{}",
                                "1 1"})
        compare(replaced(hip_x, hip_x + x + ",\"q\":"), "hip x " + x);
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {"\"hip\":", "\"h\\u0069p\":"},
             {"\"name\":\"Performer\"", "\"name\":\"Perf\\u006frmer\""},
             {"\"name\":\"Performer\"", "\"name\":\"Perf\\qormer\""},
             {"\"name\":\"Performer\"", "\"name\":\"\\ud800\""},
             {"\"name\":\"Performer\"", "\"name\":7"},
             {"\"name\":\"Performer\"", "\"name\":[7]"},
             {"\"version\":3", "\"version\":4.99"},
             {"\"version\":3", "\"version\":\"3\""},
             {"\"version\":3", "\"version\":{}"},
             {"\"fps\":", "\"fps\":[],\"f\":"},
             {"\"timestamp\":", "\"timestamp\":null,\"t\":"},
             {"\"actors\":[", "\"actors\":{},\"a\":["},
             {"\"scene\":{", "\"scene\":[],\"s\":{"},
             {"\"body\":{", "\"body\":[1],\"b\":{"},
             {"\"props\":[]", "\"props\":[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]"},
             {"\"props\":[]", "\"props\":[[[[[[[[[[1]]]]]]]]]]"},
             {"\"props\":[]", "\"props\":[1,]"},
             {"\"props\":[]", "\"props\":[\"a\":1]"},
             {"\"props\":[]", "\"props\":{\"a\" 1}"},
             {"\"props\":[]", "\"props\" : [ ] "},
             {"\"y\":", "\"w\":\"w\",\"y\":"},
         })
        compare(replaced(from, to), from + " -> " + to);
    for (const std::string tail : {" ", "\n\t", " x", "}", "{}", "]"}) {
        Bytes t = datagrams[0];
        t.insert(t.end(), tail.begin(), tail.end());
        compare(t, "followed by '" + tail + "'");
    }
    for (const std::string whole : {"", " ", "1", "\"x\"", "null", "[]", "{}", "{\"version\":3}", "tru", "{\"a\":tru"})
        compare(Bytes(whole.begin(), whole.end()), "the datagram '" + whole + "'");
    EXPECT_GT(tried, 2000);
}

}  // namespace
}  // namespace kinedex::test
