#include "cli/library.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "cli/progress.hpp"
#include "kinedex/core/offline/clip_features.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex::cli {

void for_each_motion(const std::vector<std::string>& files, const LoadOptions& options,
                     const std::function<void(std::size_t, LoadedMotion&, std::vector<FrameCodes>&)>& fn,
                     LibraryTimes& times, std::vector<SkippedFile>* skipped) {
    using clock = std::chrono::steady_clock;
    std::vector<std::exception_ptr> errors(files.size());
    std::vector<double> read_s(files.size()), feat_s(files.size());
    std::atomic<std::size_t> next{0}, done{0};
    auto work = [&] {
        MotionLoader loader(options);
        for (std::size_t i; (i = next.fetch_add(1)) < files.size();) {
            try {
                auto t0 = clock::now();
                LoadedMotion lm = loader.load(files[i]);
                auto t1 = clock::now();
                std::vector<FrameCodes> codes = compute_features(lm.poses, lm.units);
                read_s[i] = std::chrono::duration<double>(t1 - t0).count();
                feat_s[i] = std::chrono::duration<double>(clock::now() - t1).count();
                fn(i, lm, codes);
            } catch (...) {
                errors[i] = std::current_exception();
            }
            ++done;
        }
    };
    const unsigned n =
        std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(), static_cast<unsigned>(files.size())));
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < n; ++t) pool.emplace_back(work);
    {
        Progress progress("files", files.size());
        while (done < files.size()) {
            progress.update(done);
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        for (auto& t : pool) t.join();
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (errors[i]) {
            if (!skipped) std::rethrow_exception(errors[i]);
            try {
                std::rethrow_exception(errors[i]);
            } catch (const InputError& e) {
                skipped->push_back({files[i], e.what()});
            }
            continue;
        }
        times.read += read_s[i];
        times.features += feat_s[i];
    }
}

std::vector<MotionFeatures> read_library(const std::vector<std::string>& files, const LoadOptions& options,
                                         LibraryTimes& times, std::vector<SkippedFile>* skipped) {
    std::vector<MotionFeatures> out(files.size());
    for_each_motion(
        files, options,
        [&](std::size_t i, LoadedMotion& lm, std::vector<FrameCodes>& codes) {
            out[i] = index_entry(files[i], lm, std::move(codes));  // here, on the reading threads
        },
        times, skipped);
    if (skipped)  // the files that failed left empty entries
        std::erase_if(out, [](const MotionFeatures& m) { return m.motion.path.empty(); });
    return out;
}

}  // namespace kinedex::cli
