// A plain decimal token ("-12.3456") read with SSE: its length from one compare of 16
// bytes (no branch per character, where the scalar scan mispredicted once or twice a
// number at its end), its digits gathered without the dot by one shuffle and summed by
// multiply-adds. The mantissa is the same integer the scalar scan builds, so the value
// is bit for bit the scalar path's. Anything else (a '+', an exponent, 16 or more
// characters, fewer than 17 readable bytes) is left to the scalar path.
#pragma once
#include <array>
#include <bit>
#include <cstdint>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

namespace kinedex::decimal_sse {

#if defined(__SSE4_1__)
inline constexpr bool kAvailable = true;

// Shuffle masks by (token length, dot position or 16 for none): the token's digits, in
// order, right-aligned in 16 bytes; 0x80 (a zero byte) before them.
inline constexpr auto kGather = [] {
    std::array<std::array<std::uint8_t, 16>, 17 * 17> t{};
    for (int len = 0; len <= 16; ++len)
        for (int dot = 0; dot <= 16; ++dot) {
            auto& m = t[static_cast<std::size_t>(len * 17 + dot)];
            for (auto& b : m) b = 0x80;
            int digits = 0;
            for (int i = 0; i < len; ++i) digits += i != dot;
            int out = 16 - digits;
            for (int i = 0; i < len; ++i)
                if (i != dot) m[static_cast<std::size_t>(out++)] = static_cast<std::uint8_t>(i);
        }
    return t;
}();

// Reads the token at s (after any sign) when it is digits with at most one dot, 1 to 15
// characters long, and ends at a byte for which ends(byte) holds. Needs 17 readable bytes
// at s. Sets the mantissa (every digit, the dot left out) and the digits after the dot.
template <class Ends>
inline bool scan(const char* s, Ends&& ends, std::uint64_t& mantissa, int& fraction, int& length) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s));
    const __m128i d = _mm_sub_epi8(v, _mm_set1_epi8('0'));
    const __m128i digit = _mm_cmpeq_epi8(_mm_min_epu8(d, _mm_set1_epi8(9)), d);
    const __m128i dot = _mm_cmpeq_epi8(v, _mm_set1_epi8('.'));
    const unsigned digit_bits = static_cast<unsigned>(_mm_movemask_epi8(digit));
    const unsigned dot_bits = static_cast<unsigned>(_mm_movemask_epi8(dot));
    const int len = std::countr_zero(~(digit_bits | dot_bits));  // <= 16: bit 16 of ~ is set
    if (len == 16 || !ends(s[len])) return false;
    const unsigned dots = dot_bits & ((1u << len) - 1);
    if (dots & (dots - 1)) return false;  // two dots
    const int dot_at = dots ? std::countr_zero(dots) : 16;
    if (len - (dots != 0) == 0) return false;  // "." alone
    const __m128i gathered = _mm_shuffle_epi8(
        d,
        _mm_loadu_si128(reinterpret_cast<const __m128i*>(kGather[static_cast<std::size_t>(len * 17 + dot_at)].data())));
    // 16 digits, most significant first: pairs, fours, eights.
    const __m128i pairs =
        _mm_maddubs_epi16(gathered, _mm_setr_epi8(10, 1, 10, 1, 10, 1, 10, 1, 10, 1, 10, 1, 10, 1, 10, 1));
    const __m128i fours = _mm_madd_epi16(pairs, _mm_setr_epi16(100, 1, 100, 1, 100, 1, 100, 1));
    const __m128i packed = _mm_packus_epi32(fours, fours);
    const __m128i eights = _mm_madd_epi16(packed, _mm_setr_epi16(10000, 1, 10000, 1, 10000, 1, 10000, 1));
    const auto high = static_cast<std::uint64_t>(static_cast<std::uint32_t>(_mm_cvtsi128_si32(eights)));
    const auto low = static_cast<std::uint64_t>(static_cast<std::uint32_t>(_mm_extract_epi32(eights, 1)));
    mantissa = high * 100000000u + low;
    fraction = dots ? len - 1 - dot_at : 0;
    length = len;
    return true;
}
#else
inline constexpr bool kAvailable = false;
template <class Ends>
inline bool scan(const char*, Ends&&, std::uint64_t&, int&, int&) {
    return false;
}
#endif

}  // namespace kinedex::decimal_sse
