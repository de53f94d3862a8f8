// Reading many motion files into features, in parallel, with a progress bar on a terminal.
#pragma once
#include <string>
#include <vector>

#include "cli/options.hpp"
#include "core/index.hpp"

namespace kinedex::cli {

struct LibraryTimes {
    double read = 0, features = 0;  // seconds of work, summed over threads
};

// Throws InputError for the first file (in path order) that fails.
std::vector<MotionFeatures> read_library(const std::vector<std::string>& files, const LoadOptions& options,
                                         LibraryTimes& times);

}  // namespace kinedex::cli
