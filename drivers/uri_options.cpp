#include "kinedex/drivers/uri_options.hpp"

#include <fmt/format.h>

#include <sstream>
#include <stdexcept>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/text.hpp"

namespace kinedex::drivers {

std::map<std::string, std::string> parse_uri_options(const std::string& query) {
    std::map<std::string, std::string> out;
    std::stringstream ss(query);
    for (std::string kv; std::getline(ss, kv, '&');) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos)
            throw Error("device URI option '" + kv + "' needs a value (key=value)");
        out[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    return out;
}

double uri_number(const std::string& key, const std::string& value, double lo, double hi) {
    double x = 0;
    if (!parse_number(value, x) || !(x >= lo && x <= hi))
        throw Error(
            fmt::format("device URI option {}={}: a number from {:g} to {:g}", key, value, lo, hi));
    return x;
}

}  // namespace kinedex::drivers
