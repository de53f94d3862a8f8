#include "kinedex/core/offline/eval_peer.hpp"

#include <atomic>
#include <functional>
#include <limits>

#include "kinedex/core/offline/dtw_peer.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"

namespace kinedex {
namespace {

class PoseDtwPeer final : public EvalPeer {
public:
    std::string name() const override { return "DTW"; }

    void prepare(std::span<const EvalClip> clips, const RunJobs& run_jobs) override {
        poses_.assign(clips.size(), {});
        cls_.assign(clips.size(), {});
        n_ = clips.size();
        dtw_ = std::vector<std::atomic<float>>(n_ * n_);
        subsequence_ = std::vector<std::atomic<float>>(n_ * n_);
        for (auto* m : {&dtw_, &subsequence_})
            for (auto& d : *m) d.store(kUnknown);
        std::vector<std::function<void()>> jobs;
        for (std::size_t i = 0; i < clips.size(); ++i) {
            cls_[i] = clips[i].cls;
            jobs.emplace_back([&, i] {
                poses_[i] = normalized_poses(clips[i].poses, clips[i].units.femur_l, decimation_for(clips[i].fps));
            });
        }
        if (run_jobs)
            run_jobs(jobs);
        else
            for (const auto& j : jobs) j();
    }

    std::vector<bool> found(const std::string& cls, std::span<const std::size_t> train,
                            std::span<const std::size_t> test) const override {
        std::vector<std::size_t> ex, neg;
        for (std::size_t i : train) (cls_[i] == cls ? ex : neg).push_back(i);
        std::vector<bool> out(test.size(), false);
        if (ex.empty()) return out;
        std::size_t medoid = 0;
        float best = std::numeric_limits<float>::infinity();
        for (std::size_t a = 0; a < ex.size(); ++a) {
            float total = 0;
            for (std::size_t b = 0; b < ex.size(); ++b)
                if (a != b) total += cached(dtw_, ex[a], ex[b], pose_dtw);
            if (total < best) best = total, medoid = a;
        }
        std::vector<float> pos_d, neg_d;
        for (std::size_t b = 0; b < ex.size(); ++b)
            if (b != medoid) pos_d.push_back(cached(subsequence_, ex[medoid], ex[b], pose_subsequence_distance));
        for (std::size_t n : neg) neg_d.push_back(cached(subsequence_, ex[medoid], n, pose_subsequence_distance));
        const float tau = choose_threshold(pos_d, neg_d);
        for (std::size_t t = 0; t < test.size(); ++t)
            out[t] = cached(subsequence_, ex[medoid], test[t], pose_subsequence_distance) <= tau;
        return out;
    }

private:
    static constexpr float kUnknown = -1;  // distances are never negative
    using Distance = float (*)(const std::vector<PoseVector>&, const std::vector<PoseVector>&);
    // The distance of clip a's poses (as template) to clip b's, computed once: folds share
    // templates and clips. Two threads may both compute one; they store the same value.
    float cached(std::vector<std::atomic<float>>& m, std::size_t a, std::size_t b, Distance d) const {
        std::atomic<float>& slot = m[a * n_ + b];
        float v = slot.load(std::memory_order_relaxed);
        if (v == kUnknown) slot.store(v = d(poses_[a], poses_[b]), std::memory_order_relaxed);
        return v;
    }
    std::size_t n_ = 0;
    mutable std::vector<std::atomic<float>> dtw_, subsequence_;
    std::vector<std::vector<PoseVector>> poses_;
    std::vector<std::string> cls_;
};

}  // namespace

std::unique_ptr<EvalPeer> pose_dtw_peer() {
    return std::make_unique<PoseDtwPeer>();
}

}  // namespace kinedex
