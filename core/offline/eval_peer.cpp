#include "kinedex/core/offline/eval_peer.hpp"

#include <functional>
#include <future>
#include <map>
#include <mutex>

#include "kinedex/core/offline/dtw_classifier.hpp"
#include "kinedex/core/offline/dtw_poses.hpp"

namespace kinedex {
namespace {

class GrtDtwPeer final : public EvalPeer {
public:
    std::string name() const override { return "DTW (GRT)"; }

    void prepare(std::span<const EvalClip> clips, const RunJobs& run_jobs) override {
        examples_.assign(clips.size(), {});
        std::vector<std::function<void()>> jobs;
        for (std::size_t i = 0; i < clips.size(); ++i)
            jobs.emplace_back([&, i] {
                examples_[i] = {dtw_pose_series(clips[i].poses, clips[i].units.body_length), clips[i].cls};
            });
        if (run_jobs)
            run_jobs(jobs);
        else
            for (const auto& j : jobs) j();
        std::vector<const DtwExample*> all;
        for (const DtwExample& e : examples_) all.push_back(&e);
        known_ = std::make_unique<DtwTrainingDistances>(all, run_jobs);
    }

    std::vector<bool> found(const std::string& cls, std::span<const std::size_t> train,
                            std::span<const std::size_t> test) const override {
        const std::vector<std::optional<std::string>>& given = classes_given(train, test);
        std::vector<bool> out(test.size());
        for (std::size_t t = 0; t < test.size(); ++t) out[t] = given[t] == cls;
        return out;
    }

private:
    using Given = std::vector<std::optional<std::string>>;
    // The class each of `test` is given by the classifier trained on `train`: worked out
    // once per fold, whichever class's call comes first (the others wait for it).
    const Given& classes_given(std::span<const std::size_t> train, std::span<const std::size_t> test) const {
        std::vector<std::size_t> key(train.begin(), train.end());
        key.push_back(examples_.size());  // a separator no index equals
        key.insert(key.end(), test.begin(), test.end());
        std::promise<Given> mine;
        std::shared_future<Given> result;
        bool first = false;
        {
            const std::lock_guard lock(mutex_);
            auto [it, fresh] = folds_.try_emplace(key);
            if (fresh) it->second = mine.get_future().share(), first = true;
            result = it->second;
        }
        if (first) {
            try {
                std::vector<const DtwExample*> train_examples;
                for (std::size_t i : train) train_examples.push_back(&examples_[i]);
                const DtwClassifier classifier(train_examples, DtwOptions{}, known_.get());
                Given given;
                for (std::size_t i : test) given.push_back(classifier.classify(examples_[i].series));
                mine.set_value(std::move(given));
            } catch (...) {
                mine.set_exception(std::current_exception());  // the other classes' calls see the cause
            }
        }
        return result.get();  // the map keeps the shared state
    }

    std::vector<DtwExample> examples_;
    std::unique_ptr<DtwTrainingDistances> known_;
    mutable std::mutex mutex_;
    mutable std::map<std::vector<std::size_t>, std::shared_future<Given>> folds_;
};

}  // namespace

std::unique_ptr<EvalPeer> grt_dtw_peer() {
    return std::make_unique<GrtDtwPeer>();
}

}  // namespace kinedex
