#pragma once
// JSON's character classes (RFC 8259) and the unaligned word load that the Rokoko readers
// (the fast reader, its number reader and the fault finder) share.

#include <cstdint>
#include <cstring>

namespace kinedex::drivers::detail {

// Whether c is JSON's whitespace between tokens: space, tab, line feed or carriage return.
inline bool is_json_blank(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

// Whether c is an ASCII digit, 0 to 9.
inline bool is_json_digit(char c) {
    return c >= '0' && c <= '9';
}

// The sizeof(Word) bytes at p as a Word, in memory order (p needs no alignment).
template <typename Word>
inline Word load_word(const char* p) {
    Word w;
    std::memcpy(&w, p, sizeof w);
    return w;
}

// The 8 bytes at p, in memory order.
inline std::uint64_t load8(const char* p) {
    return load_word<std::uint64_t>(p);
}

}  // namespace kinedex::drivers::detail
