#include "kinedex/core/offline/error.hpp"

#include <cstdio>

namespace kinedex {

std::string printable(std::string_view s) {
    std::string out;
    for (std::size_t i = 0; i < s.size();) {
        const auto c = static_cast<unsigned char>(s[i]);
        // A whole UTF-8 sequence passes; a stray byte or a control character is escaped.
        const std::size_t n = c < 0x80             ? 1
                              : (c & 0xE0) == 0xC0 ? 2
                              : (c & 0xF0) == 0xE0 ? 3
                              : (c & 0xF8) == 0xF0 ? 4
                                                   : 0;
        bool whole = n > 0 && i + n <= s.size() && !(n == 1 && (c < 0x20 || c == 0x7F) && c != '\t');
        for (std::size_t k = 1; whole && k < n; ++k) whole = (static_cast<unsigned char>(s[i + k]) & 0xC0) == 0x80;
        if (whole) {
            out.append(s.data() + i, n);
            i += n;
        } else {
            char hex[5];
            std::snprintf(hex, sizeof hex, "\\x%02X", c);
            out += hex;
            ++i;
        }
    }
    return out;
}

namespace {
[[noreturn]] void fail(const std::string& file, const std::string& where, const std::string& msg) {
    std::string text = file;
    text.append(where);
    text.append(msg);
    throw InputError(printable(text));
}
}  // namespace

void fail_at_line(const std::string& file, std::size_t line, const std::string& msg) {
    fail(file, ":" + std::to_string(line) + ": ", msg);
}

void fail_at_byte(const std::string& file, std::uint64_t offset, const std::string& msg) {
    fail(file, ": byte " + std::to_string(offset) + ": ", msg);
}

void fail_in_file(const std::string& file, const std::string& msg) {
    fail(file, ": ", msg);
}

}  // namespace kinedex
