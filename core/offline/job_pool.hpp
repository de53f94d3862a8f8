// Jobs (jobs.hpp) on a fixed number of threads, for callers that want every core: each
// thread takes the next job not yet taken until none is left. The one place in core that
// starts threads; the work itself stays in jobs.
#pragma once
#include "kinedex/core/offline/jobs.hpp"

namespace kinedex {

// A RunJobs on `threads` threads (1: on the calling thread, in order).
RunJobs jobs_on_threads(unsigned threads);

// The machine's cores (at least 1).
unsigned all_cores();

}  // namespace kinedex
