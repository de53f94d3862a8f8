// ASF skeletons and AMC motions (CMU, HDM05 and other Acclaim exporters).
#pragma once
#include <string>
#include <vector>

#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

// Reads an ASF file. Lengths become metres (ASF `length` unit, inches), angles radians.
// The root becomes node 0 named "root"; each bone a node whose point is the bone's end.
Skeleton read_asf(const std::string& path);
Skeleton parse_asf(const std::string& path, std::string_view text);

// Reads an AMC file against its skeleton (see find_asf_for for the skeleton's path).
Motion read_amc(const std::string& path, const Skeleton& skeleton, double fps = 120.0);
Motion parse_amc(const std::string& path, std::string_view text, const Skeleton& skeleton, double fps = 120.0);

// Writes a BVH-style motion (origins, rest rotations zero) as an ASF skeleton and its AMC
// motion. Each non-root node becomes the ASF bone that ends at it, named by `bone_name`
// (so that a CMU/HDM05 table can map it); the bone carries its parent's rotation (the
// rotation that moves it in BVH), except under the root, whose rotation is the root's own.
std::string format_asf(const Motion& m, const std::vector<std::string>& bone_name);
std::string format_amc(const Motion& m, const std::vector<std::string>& bone_name);

// The contract's rule: in the AMC's folder, the .asf whose stem is the longest prefix of
// the AMC's name; else the only .asf there; else an error naming the AMC.
std::string find_asf_for(const std::string& amc_path);
// The same rule in two steps, so that a loader can list a folder once for all its clips:
// the .asf files of the AMC's folder (sorted), then the choice among them.
std::vector<std::string> asf_files_beside(const std::string& amc_path);
std::string choose_asf_for(const std::string& amc_path, const std::vector<std::string>& asfs);

}  // namespace kinedex
