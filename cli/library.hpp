// Reading many motion files into features, in parallel, with a progress bar on a terminal.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "cli/options.hpp"
#include "kinedex/core/offline/index.hpp"

namespace kinedex::cli {

struct LibraryTimes {
    double read = 0, features = 0;  // seconds of work, summed over threads
};

// Loads every file on all cores and calls fn(i, motion, features) for file i (from several
// threads at once, each i once), with a progress bar on a terminal. Throws the error of
// the first file (in path order) that fails.
void for_each_motion(const std::vector<std::string>& files, const LoadOptions& options,
                     const std::function<void(std::size_t, LoadedMotion&, std::vector<FrameCodes>&)>& fn,
                     LibraryTimes& times);

// Throws InputError for the first file (in path order) that fails.
std::vector<MotionFeatures> read_library(const std::vector<std::string>& files, const LoadOptions& options,
                                         LibraryTimes& times);

}  // namespace kinedex::cli
