// ASF skeletons and AMC motions (CMU, HDM05 and other Acclaim exporters).
#pragma once
#include <string>

#include "core/skeleton.hpp"

namespace kinedex {

// Reads an ASF file. Lengths become metres (ASF `length` unit, inches), angles radians.
// The root becomes node 0 named "root"; each bone a node whose point is the bone's end.
Skeleton read_asf(const std::string& path);
Skeleton parse_asf(const std::string& path, std::string_view text);

// Reads an AMC file against its skeleton (see find_asf_for for the skeleton's path).
Motion read_amc(const std::string& path, const Skeleton& skeleton, double fps = 120.0);
Motion parse_amc(const std::string& path, std::string_view text, const Skeleton& skeleton,
                 double fps = 120.0);

// The contract's rule: in the AMC's folder, the .asf whose stem is the longest prefix of
// the AMC's name; else the only .asf there; else an error naming the AMC.
std::string find_asf_for(const std::string& amc_path);

}  // namespace kinedex
