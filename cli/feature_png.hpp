// The picture of the 2005 paper: one row per feature, one column per frame, black for 1,
// thin marks at segment boundaries, names on the left, time axis in seconds.
#pragma once
#include <span>
#include <string>

#include "kinedex/core/runtime/feature_names.hpp"

namespace kinedex::cli {

void write_feature_png(const std::string& path, std::span<const FrameCodes> features, double fps,
                       const std::string& title);

}  // namespace kinedex::cli
