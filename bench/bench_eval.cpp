// kinedex eval and learn at their real sizes: the whole leave-one-actor-out evaluation on
// ../shared/data/hdm05 (3 folds, 189 clips) and bandai2 (7 folds, 210 clips) on one thread
// and on every core (the clips read once, outside the timing), and one learn of 30
// examples by three performers with 120 negatives (HDM05's squats and other classes).
// Skipped, saying so, without ../shared/data.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>

#include "kinedex/core/offline/eval.hpp"
#include "kinedex/core/offline/eval_clips.hpp"
#include "kinedex/core/offline/eval_peer.hpp"
#include "kinedex/core/offline/job_pool.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"

namespace kinedex {
namespace {

std::string data_set(const std::string& name) {
    return std::string(KINEDEX_SOURCE_DIR) + "/../shared/data/" + name;
}

// Each data set's clips, read once for every benchmark.
const std::vector<EvalClip>* clips_of(const std::string& name) {
    static std::map<std::string, std::vector<EvalClip>> read;
    const std::string dir = data_set(name);
    if (!std::filesystem::exists(dir + "/labels.tsv")) return nullptr;
    auto [it, fresh] = read.try_emplace(name);
    if (fresh) it->second = read_eval_clips(dir, labels_files_of(dir), jobs_on_threads(all_cores()));
    return &it->second;
}

// state.range(0): threads, 0 for every core.
void eval_bench(benchmark::State& state, const std::string& name) {
    const std::vector<EvalClip>* clips = clips_of(name);
    if (!clips) {
        state.SkipWithError(("needs ../shared/data/" + name + " (absent)").c_str());
        return;
    }
    const unsigned threads = state.range(0) == 0 ? all_cores() : static_cast<unsigned>(state.range(0));
    for (auto _ : state) {
        const std::unique_ptr<EvalPeer> peer = grt_dtw_peer();
        EvalResults r;
        EvalJob job;
        job.clips = *clips;
        job.peer = peer.get();
        job.run_jobs = jobs_on_threads(threads);
        job.results = &r;
        job.Run();
        state.counters["mean_f1"] = mean_f1(r.mt);
    }
    state.counters["threads"] = threads;
}

void BM_EvalHdm05(benchmark::State& state) {
    eval_bench(state, "hdm05");
}
void BM_EvalBandai2(benchmark::State& state) {
    eval_bench(state, "bandai2");
}
BENCHMARK(BM_EvalHdm05)->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_EvalBandai2)->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// kinedex learn's job with every choice open: 30 squats of HDM05's three actors, 120 clips
// of its other classes.
void BM_Learn30Examples120Negatives(benchmark::State& state) {
    const std::vector<EvalClip>* clips = clips_of("hdm05");
    if (!clips) {
        state.SkipWithError("needs ../shared/data/hdm05 (absent)");
        return;
    }
    std::vector<LearnClip> ex, neg;
    for (const EvalClip& c : *clips) {
        if (c.cls == "squat1Reps" && ex.size() < 30) ex.push_back({&c.columns, c.actor});
        if (c.cls != "squat1Reps" && neg.size() < 120) neg.push_back({&c.columns, c.actor});
    }
    for (auto _ : state) {
        Pattern p;
        LearnTemplateJob job;
        job.name = "squat";
        job.examples = ex;
        job.negatives = neg;
        job.pattern = &p;
        job.Run();
        benchmark::DoNotOptimize(p);
    }
    state.counters["examples"] = static_cast<double>(ex.size());
    state.counters["negatives"] = static_cast<double>(neg.size());
}
BENCHMARK(BM_Learn30Examples120Negatives)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace kinedex
