// A number of JSON's grammar (RFC 8259) read as its decimal digits, and the float that the
// correctly rounded double of it casts to, found without that double where it can be shown
// equal (docs/design.md, "Rokoko's own reader"): Rokoko Studio's poses are floats, and the
// correctly rounded parse (std::from_chars, simdjson's) is the costly part of a datagram's
// decode.
// The decimal's first 19 significant digits fit a uint64; the mantissa turned double, then
// multiplied by one or two powers of ten (10^0 to 10^22 exact in a double, 10^-1 to 10^-22
// each within half a unit in the last place), has gone through at most five roundings of
// half a unit each: it is within 5 units in the last place of the decimal, so within 6 of
// the decimal's correctly rounded double. The two cast to the same float unless a float's
// rounding boundary (the midpoint between two floats, itself a double) lies between them:
// the approximation is taken only when it is more than 16 units in the last place from
// every midpoint, and the caller falls back to a correctly rounded parse otherwise (one
// number in about 2^24), or for more digits, larger exponents or magnitudes outside a
// float's normal range. Inline: the decoder's per-number path.
#pragma once
#include <array>
#include <bit>
#include <cstdint>
#if defined(__SSSE3__) && defined(__SSE4_1__)
#include <immintrin.h>
#endif

#include "kinedex/drivers/detail/json_chars.hpp"

namespace kinedex::drivers {

struct JsonDecimal {
    std::uint64_t mantissa = 0;  // the first (up to 19) significant digits
    int exponent = 0;            // the number is mantissa × 10^exponent (when exact)
    int digits = 0;              // significant digits in mantissa
    bool negative = false;
    bool integer = true;  // neither a fraction nor an exponent
    bool exact = true;    // no significant digit other than 0 left out of mantissa
};

namespace json_number_detail {

using detail::is_json_digit;
using detail::load8;

// Whether the 8 bytes (in memory order, little-endian) are all ASCII digits.
inline bool eight_digits(std::uint64_t v) {
    return (((v & 0xF0F0F0F0F0F0F0F0) | (((v + 0x0606060606060606) & 0xF0F0F0F0F0F0F0F0) >> 4)) == 0x3333333333333333);
}
// The value of 8 ASCII digits (the first the most significant), a few multiplications.
inline std::uint32_t eight_digits_value(std::uint64_t v) {
    v -= 0x3030303030303030;
    v = (v * 10) + (v >> 8);
    const std::uint64_t mask = 0x000000FF000000FF, mul1 = 0x000F424000000064, mul2 = 0x0000271000000001;
    return static_cast<std::uint32_t>(((v & mask) * mul1 + ((v >> 16) & mask) * mul2) >> 32);
}
#if defined(__SSSE3__) && defined(__SSE4_1__)
// For k digits (0 to 16) at the start of 16 bytes: the shuffle that moves them to the end,
// zeros before them.
inline constexpr std::array<std::array<std::int8_t, 16>, 17> kDigitsToTheEnd = [] {
    std::array<std::array<std::int8_t, 16>, 17> out{};
    for (int k = 0; k <= 16; ++k)
        for (int i = 0; i < 16; ++i) out[k][i] = static_cast<std::int8_t>(i >= 16 - k ? i - (16 - k) : -128);
    return out;
}();
inline constexpr std::array<std::uint64_t, 17> kTenTo = {1,
                                                         10,
                                                         100,
                                                         1000,
                                                         10000,
                                                         100000,
                                                         1000000,
                                                         10000000,
                                                         100000000,
                                                         1000000000,
                                                         10000000000,
                                                         100000000000,
                                                         1000000000000,
                                                         10000000000000,
                                                         100000000000000,
                                                         1000000000000000,
                                                         10000000000000000};
// The run of digits at the start of the 16 bytes at p (at most 16): how many, and their
// value, in a dozen vector instructions.
inline int sixteen_digits(const char* p, std::uint64_t& value) {
    const __m128i d = _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)), _mm_set1_epi8('0'));
    const __m128i is_digit = _mm_cmpeq_epi8(_mm_min_epu8(d, _mm_set1_epi8(9)), d);
    const unsigned others = ~static_cast<unsigned>(_mm_movemask_epi8(is_digit)) & 0xFFFF;
    const int k = others == 0 ? 16 : std::countr_zero(others);
    const __m128i aligned = _mm_shuffle_epi8(
        d, _mm_loadu_si128(reinterpret_cast<const __m128i*>(kDigitsToTheEnd[static_cast<std::size_t>(k)].data())));
    const __m128i pairs =
        _mm_maddubs_epi16(aligned, _mm_setr_epi8(10, 1, 10, 1, 10, 1, 10, 1, 10, 1, 10, 1, 10, 1, 10, 1));
    const __m128i fours = _mm_madd_epi16(pairs, _mm_setr_epi16(100, 1, 100, 1, 100, 1, 100, 1));
    const __m128i packed = _mm_packus_epi32(fours, fours);
    const __m128i eights = _mm_madd_epi16(packed, _mm_setr_epi16(10000, 1, 10000, 1, 10000, 1, 10000, 1));
    value = static_cast<std::uint64_t>(static_cast<std::uint32_t>(_mm_cvtsi128_si32(eights))) * 100000000 +
            static_cast<std::uint32_t>(_mm_extract_epi32(eights, 1));
    return k;
}
#endif

// A run of digits into n: each kept in the fraction lowers the exponent, each left out of
// the integer part raises it.
inline const char* digits(const char* p, const char* end, JsonDecimal& n, bool fraction) {
#if defined(__SSSE3__) && defined(__SSE4_1__)
    if (fraction && end - p >= 16 && n.digits <= 3) {
        std::uint64_t value = 0;
        const int k = sixteen_digits(p, value);
        n.mantissa = n.mantissa * kTenTo[static_cast<std::size_t>(k)] + value;
        n.digits += k;
        n.exponent -= k;
        p += k;
        if (k < 16) return p;
    }
#endif
    if constexpr (std::endian::native == std::endian::little) {
        while (end - p >= 8 && n.digits <= 11) {
            const std::uint64_t v = load8(p);
            if (!eight_digits(v)) break;
            n.mantissa = n.mantissa * 100000000 + eight_digits_value(v);
            n.digits += 8;
            if (fraction) n.exponent -= 8;
            p += 8;
        }
    }
    for (; p < end && is_json_digit(*p); ++p) {
        if (n.digits < 19) {
            n.mantissa = n.mantissa * 10 + static_cast<std::uint64_t>(*p - '0');
            ++n.digits;
            if (fraction) --n.exponent;
        } else {
            if (*p != '0') n.exact = false;
            if (!fraction) ++n.exponent;
        }
    }
    return p;
}

inline constexpr std::array<double, 23> kPowersOfTen = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                                        1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                                        1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// The doubles nearest 10^-k (each within half a unit in the last place of it): a
// multiplication, which takes less time than a division.
inline constexpr std::array<double, 23> kInversePowersOfTen = {1e0,   1e-1,  1e-2,  1e-3,  1e-4,  1e-5,  1e-6,  1e-7,
                                                               1e-8,  1e-9,  1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15,
                                                               1e-16, 1e-17, 1e-18, 1e-19, 1e-20, 1e-21, 1e-22};

}  // namespace json_number_detail

// The number token at p (before end) into n: where it ends, or nullptr where the text is not
// a number of JSON's grammar (what follows the token is the caller's to check).
inline const char* scan_json_number(const char* p, const char* end, JsonDecimal& n) {
    using detail::is_json_digit;
    n = {};
    if (p < end && *p == '-') {
        n.negative = true;
        ++p;
    }
    if (p == end || !is_json_digit(*p)) return nullptr;
    if (*p == '0') {
        ++p;
        if (p < end && is_json_digit(*p)) return nullptr;  // a leading zero
    } else {
        p = json_number_detail::digits(p, end, n, false);
    }
    if (p < end && *p == '.') {
        ++p;
        n.integer = false;
        if (p == end || !is_json_digit(*p)) return nullptr;
        if (n.mantissa == 0)  // zeros before the first significant digit
            for (; p < end && *p == '0'; ++p) --n.exponent;
        p = json_number_detail::digits(p, end, n, true);
    }
    if (p < end && (*p == 'e' || *p == 'E')) {
        ++p;
        n.integer = false;
        bool below = false;
        if (p < end && (*p == '+' || *p == '-')) below = *p++ == '-';
        if (p == end || !is_json_digit(*p)) return nullptr;
        int e = 0;
        for (; p < end && is_json_digit(*p); ++p)
            if (e < 100000) e = e * 10 + (*p - '0');
        n.exponent += below ? -e : e;
    }
    return p;
}

// Whether the number is certainly finite and not far below a double's smallest (a parser
// takes it without a range error): its magnitude within 10^±300.
inline bool json_decimal_is_moderate(const JsonDecimal& n) {
    const int magnitude = n.exponent + n.digits;
    return magnitude >= -300 && magnitude <= 300 && n.exponent >= -400;
}

// The float of the correctly rounded double of n, "-0" (an integer) read as +0 (the
// decoder's rule), and an approximation of that double; false where the equality is not
// shown (the caller parses the token correctly rounded then).
inline bool json_decimal_to_float(const JsonDecimal& n, float& out, double& approx) {
    if (!n.exact || n.exponent < -44 || n.exponent > 22) return false;
    if (n.mantissa == 0) {
        approx = n.negative && !n.integer ? -0.0 : 0.0;
        out = static_cast<float>(approx);
        return true;
    }
    double d = static_cast<double>(n.mantissa);  // rounded once (above 2^53)
    if (n.exponent >= 0)
        d *= json_number_detail::kPowersOfTen[static_cast<std::size_t>(n.exponent)];
    else if (n.exponent >= -22)
        d *= json_number_detail::kInversePowersOfTen[static_cast<std::size_t>(-n.exponent)];
    else
        d = d * json_number_detail::kInversePowersOfTen[22] *
            json_number_detail::kInversePowersOfTen[static_cast<std::size_t>(-n.exponent - 22)];
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(d);
    const int biased = static_cast<int>(bits >> 52);               // d > 0: no sign bit
    if (biased < 1023 - 125 || biased > 1023 + 126) return false;  // outside a float's normal range
    // The 29 bits below a float's 24: a midpoint between two floats has exactly 2^28 there.
    const std::uint64_t below_float = bits & ((std::uint64_t{1} << 29) - 1);
    if (below_float - ((std::uint64_t{1} << 28) - 16) <= 32) return false;
    approx = n.negative ? -d : d;
    out = static_cast<float>(approx);
    return true;
}

// The correctly rounded double of the token [begin, end) that n was scanned from, "-0" read
// as +0; false when it is out of a double's range.
bool json_decimal_to_double(const JsonDecimal& n, const char* begin, const char* end, double& out);

}  // namespace kinedex::drivers
