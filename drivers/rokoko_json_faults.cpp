#include "kinedex/drivers/rokoko_json_faults.hpp"

#include <cstdint>

#include "kinedex/drivers/detail/json_chars.hpp"

namespace kinedex::drivers {
namespace {

using detail::is_json_blank;
using detail::is_json_digit;

bool is_structural(char c) {
    return c == '{' || c == '}' || c == '[' || c == ']' || c == ',' || c == ':';
}
// The length of the UTF-8 sequence at p (RFC 3629), 0 when it is invalid there; `left`
// bytes are there to read.
std::size_t utf8_length(const unsigned char* p, std::size_t left, bool& cut) {
    cut = false;
    const unsigned char c = p[0];
    if (c < 0x80) return 1;
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // the second byte's range
    if (c >= 0xc2 && c <= 0xdf) {
        n = 2;
    } else if (c >= 0xe0 && c <= 0xef) {
        n = 3;
        if (c == 0xe0) lo = 0xa0;
        if (c == 0xed) hi = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
        n = 4;
        if (c == 0xf0) lo = 0x90;
        if (c == 0xf4) hi = 0x8f;
    } else {
        return 0;
    }
    for (std::size_t k = 1; k < n; ++k) {
        if (k >= left) {
            cut = true;
            return 0;
        }
        const unsigned char lower = k == 1 ? lo : 0x80, upper = k == 1 ? hi : 0xbf;
        if (p[k] < lower || p[k] > upper) return 0;
    }
    return n;
}

}  // namespace

RokokoJsonFault locate_stage1_fault(const char* begin, std::size_t size, bool utf8) {
    const auto* p = reinterpret_cast<const unsigned char*>(begin);
    bool in_string = false;
    for (std::size_t i = 0; i < size;) {
        if (utf8) {
            bool cut = false;
            const std::size_t n = utf8_length(p + i, size - i, cut);
            if (n == 0) return {i, cut};
            i += n;
            continue;
        }
        const unsigned char c = p[i];
        if (in_string && c < 0x20) return {i, false};
        if (c == '"') in_string = !in_string;
        if (in_string && c == '\\') ++i;  // the escaped character
        ++i;
    }
    return {size, true};
}

RokokoJsonFault locate_unclosed_string(const char* begin, std::size_t size) {
    std::size_t opened = 0;
    bool in_string = false;
    for (std::size_t i = 0; i < size; ++i) {
        if (in_string && begin[i] == '\\') {
            ++i;
        } else if (begin[i] == '"') {
            in_string = !in_string;
            opened = i;
        }
    }
    std::size_t last = size;
    while (last > 0 && is_json_blank(begin[last - 1])) --last;
    const bool whole = last > 0 && begin[last - 1] == '}';
    return {whole ? opened : size, !whole};
}

bool is_last_token(const char* begin, std::size_t size, const char* at) {
    const char* end = begin + size;
    if (at >= end) return true;
    const char* p = at;
    if (is_structural(*p)) {
        ++p;
    } else if (*p == '"') {
        for (++p; p < end && *p != '"'; ++p)
            if (*p == '\\') ++p;
        ++p;
    } else {
        while (p < end && !is_json_blank(*p) && !is_structural(*p)) ++p;
    }
    while (p < end && is_json_blank(*p)) ++p;
    return p >= end;
}

bool is_integer_token(const char* p) {
    if (*p == '-') ++p;
    while (is_json_digit(*p)) ++p;
    return *p != '.' && *p != 'e' && *p != 'E';
}

}  // namespace kinedex::drivers
