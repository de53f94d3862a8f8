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

// A file left out, and why (its InputError's message).
struct SkippedFile {
    std::string path, why;
};

// Loads every file on all cores and calls fn(i, motion, features) for file i (from several
// threads at once, each i once), with a progress line on a terminal (cli/progress.hpp).
// Throws the error of the first file (in path order) that fails, or, given `skipped`,
// lists the files with bad input there and goes on without them.
void for_each_motion(const std::vector<std::string>& files, const LoadOptions& options,
                     const std::function<void(std::size_t, LoadedMotion&, std::vector<FrameCodes>&)>& fn,
                     LibraryTimes& times, std::vector<SkippedFile>* skipped = nullptr);

// The same rule for errors; the files skipped are not in the result.
std::vector<MotionFeatures> read_library(const std::vector<std::string>& files, const LoadOptions& options,
                                         LibraryTimes& times, std::vector<SkippedFile>* skipped = nullptr);

}  // namespace kinedex::cli
