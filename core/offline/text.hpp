// Line and token scanning over a whole file held in memory. Line ends may be
// LF, CRLF or a lone CR (classic Mac exports), mixed within one file.
// Numbers go through std::from_chars: no locale, no allocation per value. The scanning of
// one token or name (numbers, blanks, case) is core/runtime's (text.hpp there), for the
// live sources too; the parsers' bulk number scanning is private (detail/number_scan.hpp).
#pragma once
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "kinedex/core/runtime/text.hpp"

namespace kinedex {

// Reads a whole file; throws InputError naming the file when it cannot.
std::string read_file(const std::string& path);

// The text without a UTF-8 byte-order mark at its start (editors on Windows write one).
inline std::string_view without_bom(std::string_view text) {
    return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

class LineReader {
public:
    explicit LineReader(std::string_view data) : data_(data) {}
    // Next line without its terminator; false at end of data.
    bool next(std::string_view& line) {
        if (pos_ >= data_.size()) return false;
        const char* base = data_.data();
        const std::size_t n = data_.size();
        // The next LF is found once (memchr) and reused until passed, so that a file with
        // lone CRs and no LF at all is not rescanned for every line.
        if (next_lf_ < pos_ || next_lf_ == kUnknown) {
            const void* lf = std::memchr(base + pos_, '\n', n - pos_);
            next_lf_ = lf ? static_cast<std::size_t>(static_cast<const char*>(lf) - base) : n;
        }
        const void* cr = std::memchr(base + pos_, '\r', next_lf_ - pos_);
        const std::size_t end = cr ? static_cast<std::size_t>(static_cast<const char*>(cr) - base) : next_lf_;
        line = data_.substr(pos_, end - pos_);
        pos_ = end;
        if (pos_ < n) {
            if (base[pos_] == '\r' && pos_ + 1 < n && base[pos_ + 1] == '\n') ++pos_;
            ++pos_;
        }
        ++line_no_;
        return true;
    }
    // 1-based number of the line last returned by next().
    std::size_t line_no() const { return line_no_; }
    std::size_t offset() const { return pos_; }
    // Continues at `offset`, the start of the line after line `line_no` (for a parser that
    // read some lines itself).
    void seek(std::size_t offset, std::size_t line_no) {
        pos_ = offset;
        line_no_ = line_no;
        next_lf_ = kUnknown;
    }

private:
    std::string_view data_;
    static constexpr std::size_t kUnknown = static_cast<std::size_t>(-1);
    std::size_t pos_ = 0;
    std::size_t line_no_ = 0;
    std::size_t next_lf_ = kUnknown;
};

class Tokens {
public:
    explicit Tokens(std::string_view line) : rest_(line) {}
    bool next(std::string_view& tok) {
        while (!rest_.empty() && is_space(rest_.front())) rest_.remove_prefix(1);
        if (rest_.empty()) return false;
        std::size_t n = 0;
        while (n < rest_.size() && !is_space(rest_[n])) ++n;
        tok = rest_.substr(0, n);
        rest_.remove_prefix(n);
        return true;
    }
    std::string_view rest() const { return trim(rest_); }

private:
    std::string_view rest_;
};

}  // namespace kinedex
