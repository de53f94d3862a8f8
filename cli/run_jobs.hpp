// core's RunJobs on threads: the first job on the calling thread, each other on its own.
#pragma once
#include "core/jobs.hpp"

namespace kinedex::cli {

void run_jobs_on_threads(std::span<const std::function<void()>> jobs);

}  // namespace kinedex::cli
