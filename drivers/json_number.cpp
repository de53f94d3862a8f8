#include "kinedex/drivers/detail/json_number.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace kinedex::drivers {

bool json_decimal_to_double(const JsonDecimal& n, const char* begin, const char* end, double& out) {
    double d = 0;
    if (n.exact && n.mantissa <= (std::uint64_t{1} << 53) && n.exponent >= -22 && n.exponent <= 22) {
        // Both exact: one operation, correctly rounded (Clinger's fast path).
        d = static_cast<double>(n.mantissa);
        const auto& ten = json_number_detail::kPowersOfTen;
        d = n.exponent >= 0 ? d * ten[static_cast<std::size_t>(n.exponent)]
                            : d / ten[static_cast<std::size_t>(-n.exponent)];
        if (n.negative) d = -d;
    } else {
        const std::from_chars_result r = std::from_chars(begin, end, d);
        if (r.ec != std::errc{} || r.ptr != end || !std::isfinite(d)) return false;
    }
    if (d == 0 && std::signbit(d) && n.integer) d = 0;
    out = d;
    return true;
}

}  // namespace kinedex::drivers
