// core's RunJobs on threads, for reading a large file before it is replayed (or indexed):
// the first job on the calling thread, each other on its own.
#pragma once
#include "kinedex/core/offline/jobs.hpp"

namespace kinedex::drivers {

void run_jobs_on_threads(std::span<const std::function<void()>> jobs);

}  // namespace kinedex::drivers
