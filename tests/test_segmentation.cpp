// F-segments against their definition, as properties over random feature sequences.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "kinedex/core/offline/segmentation.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

std::vector<FrameCodes> random_codes(const std::vector<int>& runs) {
    std::vector<FrameCodes> out;
    FeatureCode v = 0;
    for (int r : runs) {
        v = static_cast<FeatureCode>(v ^ (1u << (static_cast<unsigned>(r) % 11)) ^ (r & 0x7ff));
        for (int i = 0; i < 1 + std::abs(r) % 7; ++i)
            out.push_back({v, static_cast<FeatureCode>(v >> 1), static_cast<FeatureCode>(v & 0xff)});
    }
    return out;
}

RC_GTEST_PROP(Segmentation, SegmentsAreMaximalRunsCoveringEveryFrame, (std::vector<int> runs, std::uint16_t mask)) {
    auto codes = random_codes(runs);
    for (int s = 0; s < kSetCount; ++s) {
        const auto set = static_cast<FeatureSet>(s);
        SegmentSequence seq = segment(codes, set, mask);
        const FeatureCode m = static_cast<FeatureCode>(mask & full_mask(set));
        int next = 0;
        for (std::size_t i = 0; i < seq.size(); ++i) {
            RC_ASSERT(seq[i].start == next);
            RC_ASSERT(seq[i].length >= 1);
            for (int f = seq[i].start; f < seq[i].start + seq[i].length; ++f)
                RC_ASSERT(static_cast<FeatureCode>(codes[f][s] & m) == seq[i].code);
            if (i > 0) RC_ASSERT(seq[i].code != seq[i - 1].code);
            next += seq[i].length;
        }
        RC_ASSERT(next == static_cast<int>(codes.size()));
    }
}

TEST(Segmentation, SubsetSegmentsMergeRuns) {
    std::vector<FrameCodes> codes = {{1, 0, 0}, {3, 0, 0}, {3, 0, 0}, {2, 0, 0}, {0, 0, 0}};
    EXPECT_EQ(segment(codes, FeatureSet::lower).size(), 4u);
    auto only_bit0 = segment(codes, FeatureSet::lower, 1);
    ASSERT_EQ(only_bit0.size(), 2u);
    EXPECT_EQ(only_bit0[0], (Segment{0, 3, 1}));
    EXPECT_EQ(only_bit0[1], (Segment{3, 2, 0}));
}

}  // namespace
}  // namespace kinedex::test

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "kinedex/core/offline/detail/number_scan.hpp"
#include "kinedex/core/offline/text.hpp"

namespace kinedex::test {
namespace {

RC_GTEST_PROP(Numbers, FastDecimalPathEqualsFromChars, (double x, unsigned precision)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", static_cast<int>(precision % 12), std::fmod(x, 1e6));
    double fast = 0, reference = 0;
    if (!parse_plain_decimal(buf, fast)) return;
    auto [p, ec] = std::from_chars(buf, buf + std::strlen(buf), reference);
    RC_ASSERT(ec == std::errc());
    RC_ASSERT(fast == reference);
    RC_ASSERT(std::signbit(fast) == std::signbit(reference));
}

// scan_number (the bulk path of the AMC reader) within two units in the last place of the
// correctly rounded value, over plain and exponent forms, and ending at the token's end.
// In a line (scan_number_in_line, the AMC reader's one-pass path) the token may also end
// at a line end.
RC_GTEST_PROP(Numbers, ScanNumberIsWithinTwoUlpOfFromChars,
              (double x, unsigned precision, bool exponent_form, bool in_line, unsigned ending)) {
    char buf[64];
    const int digits = static_cast<int>(precision % 12);
    const char* after_token = in_line ? (ending % 3 == 0 ? "\n7" : ending % 3 == 1 ? "\r\n7" : " 7") : " 7";
    if (exponent_form)
        std::snprintf(buf, sizeof buf, "%.*e%s", digits, std::fmod(x, 1e6) * std::pow(10.0, -double(ending % 30)),
                      after_token);
    else
        std::snprintf(buf, sizeof buf, "%.*f%s", digits, std::fmod(x, 1e6), after_token);
    const char* end = buf + std::strlen(buf);
    const char* token_end = std::strpbrk(buf, " \r\n");
    double fast = 0, reference = 0;
    const char* after = in_line ? scan_number_in_line(buf, end, fast) : scan_number(buf, end, fast);
    RC_ASSERT(after == token_end);
    auto [p, ec] = std::from_chars(buf, token_end, reference);
    RC_ASSERT(ec == std::errc());
    RC_ASSERT(std::abs(fast - reference) <= 2 * std::abs(reference) * 0x1p-52);
    RC_ASSERT(std::signbit(fast) == std::signbit(reference));
}

// The SSE path (tokens with 17 readable bytes after them) gives bit for bit the scalar
// path's value (a token at the end of its text) and stops at the same place, for plain
// decimals of every length and dot position, signs, and tokens it leaves to the scalar
// path (exponents, 16 or more characters, two dots).
RC_GTEST_PROP(Numbers, SsePathEqualsTheScalarPath, (std::uint64_t digits_seed, unsigned shape)) {
    std::string token = shape % 5 == 0 ? "-" : "";
    const int length = 1 + static_cast<int>(shape / 5 % 18);  // 1 to 18 characters
    const int dot = static_cast<int>(shape / 90 % 20) - 1;    // -1: none
    for (int i = 0; i < length; ++i) {
        token += i == dot ? '.' : static_cast<char>('0' + digits_seed % 10);
        digits_seed = digits_seed / 10 + (digits_seed % 7) * 1234567;
    }
    if (shape % 11 == 0) token += "e-3";
    if (shape % 13 == 0) token += ".5";  // a second dot
    const std::string padded = token + " 12345678901234567890", alone = token;
    double a = 0, b = 0;
    const char* pa = scan_number(padded.data(), padded.data() + padded.size(), a);
    const char* pb = scan_number(alone.data(), alone.data() + alone.size(), b);
    RC_ASSERT((pa == nullptr) == (pb == nullptr));
    if (!pa) return;
    RC_ASSERT(pa - padded.data() == pb - alone.data());
    RC_ASSERT(std::memcmp(&a, &b, sizeof a) == 0);
    const std::string line = token + "\n7 12345678901234567890";
    double c = 0;
    RC_ASSERT(scan_number_in_line(line.data(), line.data() + line.size(), c) == line.data() + token.size());
    RC_ASSERT(std::memcmp(&a, &c, sizeof a) == 0);
}

TEST(Numbers, ScanNumberEdgeCases) {
    double v = 0;
    auto scan = [&](std::string_view s) { return scan_number(s.data(), s.data() + s.size(), v); };
    const std::string_view tiny = "3.97569e-015";
    EXPECT_EQ(scan(tiny), tiny.data() + tiny.size());
    EXPECT_NEAR(v, 3.97569e-15, 1e-28);
    EXPECT_NE(scan("1e5"), nullptr);
    EXPECT_EQ(v, 1e5);
    EXPECT_NE(scan("+2.5"), nullptr);
    EXPECT_EQ(v, 2.5);
    EXPECT_NE(scan("1.5e-300"), nullptr);  // beyond the fast path: the general parser
    EXPECT_NEAR(v, 1.5e-300, 1e-310);
    for (std::string_view bad : {".", "-", "1.2.3", "nan", "1e999", "2x", "e5", "1e"})
        EXPECT_EQ(scan(bad), nullptr) << bad;
}

TEST(Numbers, ParseNumberEdgeCases) {
    double v;
    EXPECT_TRUE(parse_number(".0083333", v));
    EXPECT_DOUBLE_EQ(v, 0.0083333);
    EXPECT_TRUE(parse_number("+3.5", v));
    EXPECT_TRUE(parse_number("7.62852e-016", v));
    EXPECT_NEAR(v, 7.62852e-16, 1e-25);
    EXPECT_FALSE(parse_number(".", v));
    EXPECT_FALSE(parse_number("-", v));
    EXPECT_FALSE(parse_number("1.2.3", v));
    EXPECT_FALSE(parse_number("nan", v));
    EXPECT_FALSE(parse_number("1e999", v));
}

}  // namespace
}  // namespace kinedex::test
