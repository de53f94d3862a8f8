// The Rokoko decoder's fast reader (drivers/detail/rokoko_fast_reader.hpp) and its number reader
// (drivers/detail/json_number.hpp) against what they stand in for: every float the number reader
// gives equals std::from_chars's correctly rounded double cast to float, and the decoder
// with its fast reader reads real clips and sim motion sent as Studio streams them bit for
// bit as its general reader (simdjson's) alone reads them (poses, names, counters, the other
// actors heard), and refuses the same datagrams cut short or changed with the same fault.
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/drivers/detail/json_number.hpp"
#include "kinedex/drivers/detail/rokoko_fast_reader.hpp"
#include "kinedex/drivers/rokoko_decoder.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/rokoko_performer.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using Bytes = std::vector<std::uint8_t>;

// ---- the number reader ----

// The float of the correctly rounded double of `text` ("-0" as +0, the decoder's rule).
float correctly_rounded(const std::string& text) {
    double d = 0;
    std::from_chars(text.data(), text.data() + text.size(), d);
    const bool integer = text.find_first_of(".eE") == std::string::npos;
    if (d == 0 && std::signbit(d) && integer) d = 0;
    return static_cast<float>(d);
}

// Whether the number reader takes `text` fast; when it does, it must give the float the
// correctly rounded double casts to, bit for bit.
bool taken_fast(const std::string& text) {
    drivers::JsonDecimal n;
    const char* end = drivers::scan_json_number(text.data(), text.data() + text.size(), n);
    EXPECT_EQ(end, text.data() + text.size()) << text;
    float f = 0;
    double approx = 0;
    if (!drivers::json_decimal_to_float(n, f, approx)) return false;
    const float want = correctly_rounded(text);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(f), std::bit_cast<std::uint32_t>(want)) << text;
    return true;
}

std::string written(double v, int digits) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    return b;
}
std::string shortest(auto v) {
    char b[64];
    return {b, std::to_chars(b, b + sizeof b, v).ptr};
}

TEST(JsonNumber, FloatsAsSendersWriteThemAreReadAsTheCorrectlyRoundedDoubleCastsThem) {
    std::mt19937 random(11);
    std::uniform_real_distribution<double> unit(-1, 1);
    std::uniform_int_distribution<int> scale(-8, 4);
    int tried = 0, fast = 0;
    for (int i = 0; i < 40000; ++i) {
        const float f = static_cast<float>(unit(random) * std::pow(10.0, scale(random)));
        // The double the float is, shortest (the sim sender's nlohmann-json), the float
        // shortest (a sender serialising floats), and printf's 17, 9 and 6 digits.
        for (const std::string& text : {shortest(static_cast<double>(f)), shortest(f), written(f, 17), written(f, 9),
                                        written(f, 6), written(unit(random), 19)}) {
            ++tried;
            fast += taken_fast(text);
        }
    }
    EXPECT_GT(fast, tried - tried / 1000) << fast << " of " << tried << " fast";
}

TEST(JsonNumber, NearAFloatsRoundingBoundaryTheCorrectlyRoundedParseDecides) {
    // Decimals within a few parts in 10^17 of the midpoint between two floats: the fast
    // path must refuse those it cannot show, and agree on the rest.
    std::mt19937 random(5);
    std::uniform_real_distribution<float> unit(-2, 2);
    int refused = 0;
    for (int i = 0; i < 20000; ++i) {
        const float f = unit(random);
        const double mid = (static_cast<double>(f) + static_cast<double>(std::nextafter(f, 10.0f))) / 2;
        for (const double v : {mid, std::nextafter(mid, 10.0), std::nextafter(mid, -10.0)})
            for (int digits : {17, 18, 19}) refused += !taken_fast(written(v, digits));
    }
    EXPECT_GT(refused, 0);
}

TEST(JsonNumber, EdgesOfJsonsGrammarAndOfAFloat) {
    // Edges a float's fast path covers (zeros either sign, exact powers of ten up to 10^22, up
    // to 19 significant digits, exponents down to -44 inside a float's normal range): read
    // fast, and bit for bit.
    for (const std::string text :
         {"0", "-0", "-0.0", "0.0", "1", "-1", "1e2", "1E+2", "1e-2", "0.000001", "9999999999999999999",
          "1234567890123456789e-40", "1e22", "0.1", "0.30000000000000004", "123456.789", "-9998.999"})
        EXPECT_TRUE(taken_fast(text)) << text << " not read fast";
    // Past those edges (20 significant digits, 10^23, below or at a float's normal range,
    // beside its largest), or near a float's rounding boundary: fast or not, the float is
    // the correctly rounded double's.
    for (const std::string text :
         {"99999999999999999999", "1e-44", "1e-45", "1e-38", "1.1754943508222875e-38", "3.4028234663852886e38", "1e23"})
        taken_fast(text);
    for (const std::string text : {"-0.12345678901234567", "0.0000000000000000001", "1234.123456789012345",
                                   "1234.1234567890123456", "0.1234567890123456789", "0.12345678901234567891",
                                   "9.9999999999999999999", "-1.0", "12.5e1", "-1.11202722787857056"})
        taken_fast(text);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(correctly_rounded("-0.0")), 0x80000000u);
    for (const std::string text : {"01", "1.", "-", ".5", "+1", "1e", "1e+", "-a", "", "--1", "00.5", "-01.5"}) {
        drivers::JsonDecimal n;
        EXPECT_EQ(drivers::scan_json_number(text.data(), text.data() + text.size(), n), nullptr) << text;
    }
    drivers::JsonDecimal n;
    const std::string after = "1.5,";
    EXPECT_EQ(drivers::scan_json_number(after.data(), after.data() + after.size(), n), after.data() + 3);
}

// ---- the decoder, fast and general ----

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
    EXPECT_TRUE(same_bits(want.bones, got.bones));  // every joint's, present or not
}

std::vector<std::int64_t> counts(const drivers::RokokoCounters& c) {
    return {c.datagrams,  c.frames,        c.oversized,     c.compressed,     c.not_json,
            c.truncated,  c.too_deep,      c.wrong_version, c.missing_fields, c.missing_joints,
            c.bad_values, c.without_actor, c.other_actors};
}

sim::RokokoPerformer performer_of(const Motion& m) {
    const RigMap rig = map_rig(m.skeleton, m.path);
    return sim::RokokoPerformer(sim::VmcPerformer(m, rig, is_z_up(m, rig, UpAxis::automatic)));
}
// Real clips (HDM05's AMC, CMU's BVH), two of each.
std::vector<sim::RokokoPerformer> real_performers() {
    std::vector<sim::RokokoPerformer> out;
    for (const char* folder : {"hdm05", "cmu"}) {
        const std::vector<std::string> paths = expand_motion_paths({data_dir() + "/" + folder});
        for (std::size_t k = 0; k < paths.size() && k < 2; ++k) out.push_back(performer_of(read_motion(paths[k])));
    }
    return out;
}
std::vector<sim::RokokoPerformer> sim_performers() {
    std::vector<sim::RokokoPerformer> out;
    for (std::uint64_t seed : {3, 8})
        out.push_back(performer_of(
            sim::make_session(sim::spec_for_duration({sim::Action::idle, sim::Action::wave}, 2, seed)).motion));
    return out;
}

// Up to 240 datagrams of two actors, as `kinedex send --to rokoko` sends two performers.
std::vector<Bytes> datagrams_of(const sim::RokokoPerformer& a, const sim::RokokoPerformer& b) {
    std::vector<Bytes> out;
    for (int i = 0; i < a.frames() && i < 240; ++i)
        out.push_back(sim::rokoko_datagram(
            {{"Other", &b.frame(i % b.frames()), b.hip_height()}, {"Performer", &a.frame(i), a.hip_height()}},
            10 + i / a.fps(), a.fps()));
    return out;
}

// Both ways of reading every datagram give the same poses, counters and actors heard,
// following each actor and the first heard, with the other actor also followed.
void expect_read_alike(const std::vector<sim::RokokoPerformer>& performers) {
    ASSERT_GE(performers.size(), 2u);
    drivers::RokokoFastRead fast_read;
    for (std::size_t k = 0; k < performers.size(); ++k) {
        const std::vector<Bytes> datagrams = datagrams_of(performers[k], performers[(k + 1) % performers.size()]);
        for (const Bytes& d : datagrams) ASSERT_TRUE(drivers::read_rokoko_fast(d, fast_read)) << "not read fast";
        for (const char* actor : {"Performer", "", "Other"}) {
            Heard general_heard, fast_heard, general_other, fast_other;
            drivers::RokokoDecoder general(general_heard, actor), fast(fast_heard, actor);
            general.read_generally_only(true);
            general.also_follow(general_other, "Other");
            fast.also_follow(fast_other, "Other");
            for (const Bytes& d : datagrams) ASSERT_EQ(general.feed(d).failed(), fast.feed(d).failed());
            EXPECT_EQ(counts(general.counters()), counts(fast.counters()));
            EXPECT_STREQ(general.actor(), fast.actor());
            EXPECT_EQ(general_heard.others, fast_heard.others);
            ASSERT_EQ(general_heard.poses.size(), datagrams.size());
            ASSERT_EQ(fast_heard.poses.size(), datagrams.size());
            for (std::size_t i = 0; i < datagrams.size(); ++i)
                expect_same_pose(general_heard.poses[i], fast_heard.poses[i]);
            ASSERT_EQ(general_other.poses.size(), fast_other.poses.size());
            for (std::size_t i = 0; i < general_other.poses.size(); ++i)
                expect_same_pose(general_other.poses[i], fast_other.poses[i]);
        }
    }
}

TEST(RokokoFastReader, RealClipsSentReadBackBitForBitAsTheGeneralReaderReadsThem) {
    KINEDEX_REQUIRE_DATA();
    expect_read_alike(real_performers());
}

TEST(RokokoFastReader, SimMotionSentReadsBackBitForBitAsTheGeneralReaderReadsIt) {
    expect_read_alike(sim_performers());
}

// The fault a datagram alone gets, the counters it leaves and the poses it delivers.
struct Refusal {
    bool failed;
    std::string reason, field, part;
    std::vector<std::int64_t> counters;
    std::size_t offset;
    std::vector<std::string> others;
    std::vector<drivers::RokokoPose> poses;
    // All but the poses' values (compared by expect_same_pose).
    bool same_outcome(const Refusal& o) const {
        return std::tie(failed, reason, field, part, counters, offset, others) ==
                   std::tie(o.failed, o.reason, o.field, o.part, o.counters, o.offset, o.others) &&
               poses.size() == o.poses.size();
    }
};
Refusal refusal(const Bytes& d, bool general) {
    Heard heard;
    drivers::RokokoDecoder decoder(heard, "Performer");
    decoder.read_generally_only(general);
    const Fault f = decoder.feed(d);
    return {f.failed(), f.reason(),   f.field(),  f.part(), counts(decoder.counters()),
            f.offset(), heard.others, heard.poses};
}

// Every way a datagram is refused (cut short anywhere, a byte changed to one of JSON's own,
// a letter, a control character, 0xff; numbers at JSON's edges, escapes, nesting, blanks):
// the same fault, field, part, offset and counters either way, and where one is accepted
// changed (-0, 1E2, a key repeated, blanks), the same poses bit for bit.
TEST(RokokoFastReader, DatagramsCutOrChangedAreRefusedAsTheGeneralReaderRefusesThem) {
    const std::vector<sim::RokokoPerformer> performers = sim_performers();
    const std::vector<Bytes> datagrams = datagrams_of(performers[0], performers[1]);
    std::mt19937 random(7);
    const std::string bytes = std::string("{}[],:\"0123456789.-+eEtrufalsn \\x\x01\xff");
    int tried = 0, differ = 0;
    std::size_t poses_compared = 0;
    auto compare = [&](const Bytes& d, const std::string& what) {
        ++tried;
        const Refusal a = refusal(d, true), b = refusal(d, false);
        if (a.same_outcome(b)) {
            SCOPED_TRACE(what);
            for (std::size_t i = 0; i < a.poses.size(); ++i) expect_same_pose(a.poses[i], b.poses[i]);
            poses_compared += a.poses.size();
            return;
        }
        if (++differ > 10) return;
        ADD_FAILURE() << what << ": general " << a.reason << " (" << a.field << " " << a.part << ") at " << a.offset
                      << ", fast " << b.reason << " (" << b.field << " " << b.part << ") at " << b.offset << "\n"
                      << std::string(d.begin(), d.end()).substr(a.offset > 80 ? a.offset - 80 : 0, 160);
    };
    for (std::size_t i = 0; i < datagrams.size(); i += 40) {
        const Bytes& d = datagrams[i];
        for (std::size_t n = 0; n < d.size(); n += 1 + random() % 97)
            compare(Bytes(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(n)), "cut at " + std::to_string(n));
        for (int k = 0; k < 150; ++k) {
            Bytes changed = d;
            const std::size_t at = random() % d.size();
            changed[at] = static_cast<std::uint8_t>(bytes[random() % bytes.size()]);
            compare(changed, "byte " + std::to_string(at) + " changed");
        }
    }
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
                                "1 1",
                                "9999.5",
                                "10000",
                                "10000.000000000001",
                                "-10000",
                                "1e4",
                                "0.00000000000000000000000000000000000000000000001",
                                "1e-39"})
        compare(replaced(hip_x, hip_x + x + ",\"q\":"), "hip x " + x);
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {"\"hip\":", "\"h\\u0069p\":"},
             {"\"name\":\"Performer\"", "\"name\":\"Perf\\u006frmer\""},
             {"\"name\":\"Performer\"", "\"name\":\"Perf\\qormer\""},
             {"\"name\":\"Performer\"", "\"name\":\"\\ud800\""},
             {"\"name\":\"Performer\"", "\"name\":\"J\xc3\xb6rg\""},
             {"\"name\":\"Performer\"", "\"name\":7"},
             {"\"name\":\"Performer\"", "\"name\":[7]"},
             {"\"name\":\"Performer\"", "\"name\":\"" + std::string(64, 'P') + "\""},
             {"\"version\":3", "\"version\":4.99"},
             {"\"version\":3", "\"version\":5"},
             {"\"version\":3", "\"version\":\"3\""},
             {"\"version\":3", "\"version\":{}"},
             {"\"version\":3,", ""},
             {"\"fps\":", "\"fps\":[],\"f\":"},
             {"\"fps\":", "\"fps\":0,\"f\":"},
             {"\"timestamp\":", "\"timestamp\":null,\"t\":"},
             {"\"timestamp\":", "\"timestamp\":-0,\"t\":"},
             {"\"actors\":[", "\"actors\":{},\"a\":["},
             {"\"actors\":[", "\"actors\":7,\"a\":["},
             {"\"scene\":{", "\"scene\":[],\"s\":{"},
             {"\"scene\":{", "\"scene\":1,\"s\":{"},
             {"\"body\":{", "\"body\":[1],\"b\":{"},
             {"\"body\":{", "\"body\":{\"hip\":1,\"spine\":{}},\"b\":{"},
             {"\"props\":[]", "\"props\":[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]"},
             {"\"props\":[]", "\"props\":[[[[[[[[[[1]]]]]]]]]]"},
             {"\"props\":[]", "\"props\":[1,]"},
             {"\"props\":[]", "\"props\":[\"a\":1]"},
             {"\"props\":[]", "\"props\":{\"a\" 1}"},
             {"\"props\":[]", "\"props\" : [ ] "},
             {"\"props\":[]", "\"props\":[true,false,null,\"\",-1.5e3,{}]"},
             {"\"y\":", "\"w\":\"w\",\"y\":"},
             {"\"y\":", "\"w\":[1],\"y\":"},
             {"\"y\":", "\"xx\":1,\"\":2,\"y\":"},
             {"\"rotation\":{\"x\":", "\"rotation\":{\"x\":0.5,\"x\":"},
             {"\"rotation\":{", "\"rotation\": {"},
             {"},\"rotation\"", "},\"scale\":{\"x\":1},\"rotation\""},
             {"\"w\":", "\"w\":2,\"w\":"},
             {"\"w\":", "\"w\":0,\"w\":"},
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
    EXPECT_GT(poses_compared, 100u);  // datagrams changed but accepted, compared by value
}

// Blanks between every token (JSON pretty-printed) are read by the fast reader's field by
// field walk, as the general reader reads them.
TEST(RokokoFastReader, BlanksBetweenTokensAreReadAlike) {
    const std::vector<sim::RokokoPerformer> performers = sim_performers();
    const std::vector<Bytes> datagrams = datagrams_of(performers[0], performers[1]);
    for (std::size_t i = 0; i < datagrams.size(); i += 60) {
        std::string text;
        for (std::uint8_t c : datagrams[i]) {
            text.push_back(static_cast<char>(c));
            if (c == ',' || c == ':' || c == '{' || c == '[') text += "\n\t ";
        }
        const Bytes d(text.begin(), text.end());
        drivers::RokokoFastRead fast_read;
        EXPECT_TRUE(drivers::read_rokoko_fast(d, fast_read));
        Heard general_heard, fast_heard;
        drivers::RokokoDecoder general(general_heard, "Performer"), fast(fast_heard, "Performer");
        general.read_generally_only(true);
        ASSERT_FALSE(general.feed(d).failed());
        ASSERT_FALSE(fast.feed(d).failed());
        ASSERT_EQ(general_heard.poses.size(), 1u);
        ASSERT_EQ(fast_heard.poses.size(), 1u);
        expect_same_pose(general_heard.poses[0], fast_heard.poses[0]);
    }
}

}  // namespace
}  // namespace kinedex::test
