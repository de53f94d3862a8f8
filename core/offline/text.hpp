// Line and token scanning over a whole file held in memory. Line ends may be
// LF, CRLF or a lone CR (classic Mac exports), mixed within one file.
// Numbers go through std::from_chars: no locale, no allocation per value.
#pragma once
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "kinedex/core/offline/detail/decimal_sse.hpp"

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

inline bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

inline std::string_view trim(std::string_view s) {
    while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
    while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    return s;
}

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

// Powers of ten that doubles hold exactly (10^0 to 10^22), and the nearest doubles to
// their reciprocals.
inline constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
inline constexpr double kPow10Negative[] = {1e0,   1e-1,  1e-2,  1e-3,  1e-4,  1e-5,  1e-6,  1e-7,
                                            1e-8,  1e-9,  1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15,
                                            1e-16, 1e-17, 1e-18, 1e-19, 1e-20, 1e-21, 1e-22};

// Plain decimals ("-12.3456", at most 15 significant digits) by Clinger's fast path: the
// digits as an exact integer divided by an exact power of ten is the correctly rounded
// double, the same value from_chars gives, several times faster. False when it does not
// apply (exponents, long mantissas); the caller then uses from_chars.
inline bool parse_plain_decimal(std::string_view tok, double& out) {
    std::size_t i = 0;
    const bool negative = !tok.empty() && tok[0] == '-';
    if (negative) ++i;
    std::uint64_t mantissa = 0;
    int digits = 0, fraction = -1;
    for (; i < tok.size(); ++i) {
        const char c = tok[i];
        if (c >= '0' && c <= '9') {
            if (mantissa || c != '0') ++digits;
            mantissa = mantissa * 10 + static_cast<unsigned>(c - '0');
            if (fraction >= 0) ++fraction;
        } else if (c == '.' && fraction < 0) {
            fraction = 0;
        } else {
            return false;
        }
        if (digits > 15) return false;
    }
    if (i == (negative ? 1u : 0u) || (fraction == 0 && i == (negative ? 2u : 1u))) return false;  // "", "-", "."
    double v = static_cast<double>(mantissa);
    if (fraction > 0) v /= kPow10[fraction > 22 ? 22 : fraction];
    if (fraction > 22) return false;
    out = negative ? -v : v;
    return true;
}

// Parses a finite decimal number (a leading '+' is allowed); false otherwise.
inline bool parse_number(std::string_view tok, double& out) {
    if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
    if (parse_plain_decimal(tok, out)) return true;
    auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
    return ec == std::errc() && ptr == tok.data() + tok.size() && std::isfinite(out);
}

// The token starting at p (up to a blank or `end`) as a number, for bulk values stored as
// float: returns the pointer after the token, or nullptr when it is not a finite number.
// Within 1.5 units in the last place of the correctly rounded double (parse_number): the
// power of ten is multiplied, not divided (a division per value was a sixth of an AMC
// file's parse), which float storage does not see. Plain decimals take one pass here;
// exponents, long mantissas and errors go to the out-of-line general path.
const char* scan_number_general(const char* p, const char* end, double& out);
inline bool is_line_end(char c) {
    return c == '\n' || c == '\r';
}
// kInLine: the token may also end at a line end ('\n' or '\r', left unread), for parsers
// that read a line's values without splitting the text into lines first.
template <bool kInLine>
inline const char* scan_number_to(const char* p, const char* end, double& out) {
    if constexpr (decimal_sse::kAvailable) {  // the common plain decimal, without a branch per character
        const char* s = p + (p < end && *p == '-');
        std::uint64_t mantissa;
        int fraction, length;
        if (end - s >= 17 &&
            decimal_sse::scan(
                s, [](char c) { return is_space(c) || (kInLine && is_line_end(c)); }, mantissa, fraction, length)) {
            const double v = static_cast<double>(mantissa) * kPow10Negative[fraction];
            out = s != p ? -v : v;
            return s + length;
        }
    }
    const char* q = p;
    const bool negative = q < end && *q == '-';
    if (q < end && (*q == '-' || *q == '+')) ++q;
    const char* first = q;
    const char* dot = nullptr;
    std::uint64_t mantissa = 0;
    for (; q < end; ++q) {
        const unsigned d = static_cast<unsigned>(static_cast<unsigned char>(*q)) - '0';
        if (d <= 9)
            mantissa = mantissa * 10 + d;
        else if (*q == '.' && !dot)
            dot = q;
        else
            break;
    }
    const std::ptrdiff_t digits = q - first - (dot != nullptr);
    // The power of ten the mantissa is scaled by: minus the fraction's digits, plus a short
    // exponent ("2.9122e-014", as exporters write tiny values).
    std::ptrdiff_t scale = dot ? -(q - dot - 1) : 0;
    if (q < end && (*q == 'e' || *q == 'E') && digits > 0) {
        const char* e = q + 1;
        const bool down = e < end && *e == '-';
        if (e < end && (*e == '-' || *e == '+')) ++e;
        const char* exponent_digits = e;
        int exponent = 0;
        while (e < end && *e >= '0' && *e <= '9' && e - exponent_digits < 3) exponent = exponent * 10 + (*e++ - '0');
        if (e > exponent_digits) {
            scale += down ? -exponent : exponent;
            q = e;
        } else {
            scale = 1000;  // malformed: the general path decides
        }
    }
    // At most 19 digits cannot overflow, and a mantissa below 2^53 converts exactly.
    if (digits == 0 || digits > 19 || mantissa > (std::uint64_t{1} << 53) || scale < -22 || scale > 22 ||
        (q < end && !is_space(*q) && !(kInLine && is_line_end(*q)))) {
        if constexpr (kInLine) {
            const char* e = p;
            while (e < end && !is_space(*e) && !is_line_end(*e)) ++e;
            return scan_number_general(p, e, out) == e ? e : nullptr;
        } else {
            return scan_number_general(p, end, out);
        }
    }
    const double m = static_cast<double>(mantissa);
    const double v = scale < 0 ? m * kPow10Negative[-scale] : m * kPow10[scale];
    out = negative ? -v : v;
    return q;
}
inline const char* scan_number(const char* p, const char* end, double& out) {
    return scan_number_to<false>(p, end, out);
}
inline const char* scan_number_in_line(const char* p, const char* end, double& out) {
    return scan_number_to<true>(p, end, out);
}

// Each blank-separated number of `text`, in order, handed to take(value); false at the
// first token that is not a number, with `bad` set to it.
template <class Take>
bool for_each_number(std::string_view text, Take&& take, std::string_view& bad) {
    for (const char *p = text.data(), *end = p + text.size();;) {
        while (p < end && is_space(*p)) ++p;
        if (p == end) return true;
        double v;
        const char* after = scan_number(p, end, v);
        if (!after) {
            const char* e = p;
            while (e < end && !is_space(*e)) ++e;
            bad = std::string_view(p, static_cast<std::size_t>(e - p));
            return false;
        }
        take(v);
        p = after;
    }
}

inline bool parse_int(std::string_view tok, long& out) {
    if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
    auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
    return ec == std::errc() && ptr == tok.data() + tok.size();
}

// ASCII lower-case copy, for keyword and name comparisons.
std::string lower(std::string_view s);

}  // namespace kinedex
