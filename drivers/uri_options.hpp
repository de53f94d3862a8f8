// The options of a device URI after '?': key=value pairs joined by '&'.
#pragma once
#include <map>
#include <string>

namespace kinedex::drivers {

// Throws Error for a pair without '='.
std::map<std::string, std::string> parse_uri_options(const std::string& query);
// A number in [lo, hi]; throws Error naming the option and its range.
double uri_number(const std::string& key, const std::string& value, double lo, double hi);

}  // namespace kinedex::drivers
