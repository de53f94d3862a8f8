#include "kinedex/drivers/run_jobs.hpp"

#include <system_error>
#include <thread>
#include <vector>

namespace kinedex::drivers {

void run_jobs_on_threads(std::span<const std::function<void()>> jobs) {
    if (jobs.empty()) return;
    std::vector<std::thread> others;
    for (std::size_t k = 1; k < jobs.size(); ++k) {
        try {
            others.emplace_back(jobs[k]);
        } catch (const std::system_error&) {  // no thread to be had: here, then
            jobs[k]();
        }
    }
    jobs[0]();
    for (auto& t : others) t.join();
}

}  // namespace kinedex::drivers
