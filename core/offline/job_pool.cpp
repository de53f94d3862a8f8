#include "kinedex/core/offline/job_pool.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <thread>
#include <vector>

namespace kinedex {

unsigned all_cores() {
    return std::max(1u, std::thread::hardware_concurrency());
}

RunJobs jobs_on_threads(unsigned threads) {
    assert(threads >= 1);
    return [threads](std::span<const std::function<void()>> jobs) {
        std::atomic<std::size_t> next{0};
        auto work = [&] {
            for (std::size_t i; (i = next.fetch_add(1)) < jobs.size();) jobs[i]();
        };
        const unsigned helpers = std::min<std::size_t>(threads, jobs.size()) - (jobs.empty() ? 0 : 1);
        std::vector<std::thread> pool;
        for (unsigned t = 0; t < helpers; ++t) pool.emplace_back(work);
        work();  // the calling thread is one of them
        for (std::thread& t : pool) t.join();
    };
}

}  // namespace kinedex
