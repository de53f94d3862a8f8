#include "kinedex/core/offline/text.hpp"

#include <fstream>
#include <sstream>

#include "kinedex/core/offline/detail/number_scan.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/file_text.hpp"

namespace kinedex {

std::string read_file(const std::string& path) {
    std::size_t size = 0;
    const int fd = open_regular_file(path, size);
    std::string data(size, '\0');
    read_whole_file(path, fd, data.data(), size);
    return data;
}

const char* scan_number_general(const char* p, const char* end, double& out) {
    const char* q = p;
    while (q < end && !is_space(*q)) ++q;
    const std::string_view tok(p, static_cast<std::size_t>(q - p));
    // A short exponent, as exporters write tiny values ("3.97569e-015"): the mantissa part
    // through the fast path, then a multiplication by the power of ten.
    const std::size_t e = tok.find_first_of("eE");
    if (e != std::string_view::npos && e > 0 && e + 1 < tok.size()) {
        long x = 0;
        double m = 0;
        const char* mantissa_end = p + e;
        if (parse_int(tok.substr(e + 1), x) && x >= -22 && x <= 22 && scan_number(p, mantissa_end, m) == mantissa_end) {
            out = x >= 0 ? m * kPow10[x] : m / kPow10[-x];
            return q;
        }
    }
    return parse_number(tok, out) ? q : nullptr;
}

}  // namespace kinedex
