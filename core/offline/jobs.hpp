// Work that may be split across cores. core has no threads: a caller that has them hands
// core a way to run several jobs at once, and core cuts its work (a large file's frame
// lines) into that many jobs.
#pragma once
#include <functional>
#include <span>

namespace kinedex {

// Runs every job once, in any order or at the same time, and returns when all are done.
// Jobs do not throw. Empty: the work is done in one piece on the calling thread.
using RunJobs = std::function<void(std::span<const std::function<void()>> jobs)>;

}  // namespace kinedex
