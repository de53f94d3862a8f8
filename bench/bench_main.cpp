// kinedex_bench: index build, forward kinematics and query latency at the paper's scale
// (1,288,846 frames: HDM05 clips of ../shared/data repeated, or sim/ motion without it),
// index versus brute-force scan side by side. Run: build/bin/kinedex_bench --benchmark_format=json
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/index_frames.hpp"
#include "kinedex/core/offline/library_search.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/query.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/drivers/run_jobs.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "least_work.hpp"

namespace kinedex {
namespace {

constexpr std::size_t kPaperFrames = 1'288'846;

struct Corpus {
    std::vector<LoadedMotion> motions;    // distinct recordings
    std::vector<const LoadedMotion*> db;  // repeated to paper scale
    std::size_t frames = 0;
    std::string source;
};

const Corpus& corpus() {
    static Corpus c = [] {
        Corpus c;
        std::string data = std::string(KINEDEX_SOURCE_DIR) + "/../shared/data/hdm05";
        if (std::filesystem::is_directory(data)) {
            for (const auto& f : expand_motion_paths({data})) c.motions.push_back(load_motion(f));
            c.source = "hdm05";
        } else {
            for (std::uint64_t seed = 1; seed <= 8; ++seed) {
                sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 120, seed));
                LoadedMotion lm;
                lm.motion = std::move(s.motion);
                lm.rig = map_rig(lm.motion.skeleton, "sim");
                lm.poses = compute_poses(lm.motion, lm.rig);
                lm.units = rest_body_units(lm.motion.skeleton, lm.rig);
                c.motions.push_back(std::move(lm));
            }
            c.source = "sim";
        }
        while (c.frames < kPaperFrames)
            for (const auto& m : c.motions) {
                c.db.push_back(&m);
                c.frames += static_cast<std::size_t>(m.poses.frames);
            }
        return c;
    }();
    return c;
}

// Runs fn(i) for i in [0, n) on every core (core/ has no threads; its callers do), or
// fn(i, worker) with a State of each worker's own.
template <class State = int, class Fn>
void parallel_for(std::size_t n, Fn fn) {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < std::max(1u, std::thread::hardware_concurrency()); ++t)
        pool.emplace_back([&] {
            State worker{};
            for (std::size_t i; (i = next.fetch_add(1)) < n;) {
                if constexpr (std::is_invocable_v<Fn, std::size_t, State&>)
                    fn(i, worker);
                else
                    fn(i);
            }
        });
    for (auto& t : pool) t.join();
}

std::vector<MotionFeatures> features_of_db() {
    const auto& db = corpus().db;
    std::vector<MotionFeatures> out(db.size());
    parallel_for(db.size(), [&](std::size_t i) {
        const LoadedMotion* m = db[i];
        out[i] = {{m->motion.path, m->poses.frames, m->poses.fps}, compute_features(m->poses, m->units), {}, {}};
        segment_all_sets(out[i]);  // on this thread, as `kinedex index` does
    });
    return out;
}

double peak_rss_mb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss) / 1024.0;
}

const Index& paper_index() {
    static Index index = build_index(features_of_db());
    return index;
}

// From joint positions: features, segments and lists of all three sets.
void BM_IndexBuildFromPositions(benchmark::State& state) {
    const Corpus& c = corpus();
    double features_s = 0, index_s = 0;  // the parallel feature pass, then the one-thread index
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto features = features_of_db();
        const auto t1 = std::chrono::steady_clock::now();
        Index index = build_index(features);
        index_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        features_s += std::chrono::duration<double>(t1 - t0).count();
        benchmark::DoNotOptimize(index.sets[0].entries.data());
    }
    state.counters["features_ms"] = 1e3 * features_s / static_cast<double>(state.iterations());
    state.counters["index_ms"] = 1e3 * index_s / static_cast<double>(state.iterations());
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * c.frames));
    state.counters["frames"] = static_cast<double>(c.frames);
    state.counters["frames_per_s"] =
        benchmark::Counter(static_cast<double>(c.frames), benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(c.source);
}

// Forward kinematics from joint angles, all cores over the paper-scale database.
void BM_ForwardKinematics(benchmark::State& state) {
    const Corpus& c = corpus();
    for (auto _ : state)
        parallel_for(c.db.size(), [&](std::size_t i) {
            Poses p = compute_poses(c.db[i]->motion, c.db[i]->rig, UpAxis::y);
            benchmark::DoNotOptimize(p.joints.data());
        });
    state.counters["frames_per_s"] =
        benchmark::Counter(static_cast<double>(c.frames), benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(c.source);
}

// Everything from files on disk: read, parse, rig, kinematics, features, segments, lists.
void BM_IndexBuildFromFiles(benchmark::State& state) {
    const Corpus& c = corpus();
    std::vector<std::string> files;
    for (const auto& m : c.motions) files.push_back(m.motion.path);
    if (c.source != "hdm05") {
        state.SkipWithError("needs ../shared/data (files on disk)");
        return;
    }
    std::size_t frames = 0;
    for (auto _ : state) {
        std::vector<MotionFeatures> out(files.size());
        parallel_for<MotionLoader>(files.size(), [&](std::size_t i, MotionLoader& loader) {  // as `kinedex index`
            LoadedMotion lm = loader.load(files[i]);
            out[i] = {{files[i], lm.poses.frames, lm.poses.fps}, compute_features(lm.poses, lm.units), {}, {}};
            segment_all_sets(out[i]);
        });
        Index index = build_index(out);
        frames = index.frames();
        benchmark::DoNotOptimize(index.sets[0].entries.data());
    }
    state.counters["frames"] = static_cast<double>(frames);
    state.counters["frames_per_s"] =
        benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}

// Random example queries of |Q| segments cut from the database itself.
std::vector<Query> random_queries(int length, QueryMode mode, int count) {
    const Index& index = paper_index();
    std::mt19937 rng(static_cast<unsigned>(length * 31 + static_cast<int>(mode)));
    std::vector<Query> out;
    while (static_cast<int>(out.size()) < count) {
        const int s = static_cast<int>(rng() % kSetCount);
        const SetIndex& set = index.sets[s];
        const auto m = static_cast<std::uint32_t>(rng() % corpus().motions.size());
        const SegmentSequence& seq = set.segments[m];
        if (static_cast<int>(seq.size()) < length) continue;
        const auto at = rng() % (seq.size() - length + 1);
        Query q;
        q.set = static_cast<FeatureSet>(s);
        q.mode = mode;
        // Adaptive: half the features don't care.
        const FeatureCode mask =
            mode == QueryMode::exact ? full_mask(q.set) : static_cast<FeatureCode>(full_mask(q.set) & 0x5555);
        FeatureCode prev = 0xFFFF;
        for (int k = 0; k < length; ++k) {
            FeatureCode v = seq[at + k].code & mask;
            if (mode != QueryMode::exact && v == prev) continue;
            q.elements.push_back(mode == QueryMode::exact ? QueryElement{{seq[at + k].code}}
                                                          : element_from_mask(q.set, mask, v));
            prev = v;
        }
        out.push_back(std::move(q));
    }
    return out;
}

template <bool kScan>
void BM_Query(benchmark::State& state) {
    const Index& index = paper_index();
    const auto mode = static_cast<QueryMode>(state.range(1));
    auto queries = random_queries(static_cast<int>(state.range(0)), mode, kScan ? 40 : 400);
    std::vector<double> us;
    std::size_t hits = 0, i = 0;
    for (auto _ : state) {
        const Query& q = queries[i++ % queries.size()];
        auto t0 = std::chrono::steady_clock::now();
        auto h = kScan ? scan_query(index.sets[static_cast<int>(q.set)], q)
                       : run_query(index.sets[static_cast<int>(q.set)], q);
        us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
        hits += h.size();
        benchmark::DoNotOptimize(h.data());
    }
    std::sort(us.begin(), us.end());
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    state.counters["hits_per_query"] = static_cast<double>(hits) / static_cast<double>(us.size());
    state.counters["db_frames"] = static_cast<double>(corpus().frames);
}

// The index and the scan on the same queries, each query timed by both (the index as the
// median of 5 timings of 10 runs each, the scan of 3 single runs: a clock read costs about
// 30 ns here, a tenth of a 20-segment index query), both into one reused hit vector: the
// per-query speed-up, its median and its lowest.
void BM_IndexVsScan(benchmark::State& state) {
    const Index& index = paper_index();
    const auto queries = random_queries(static_cast<int>(state.range(0)), QueryMode::exact, 40);
    auto median_us = [](auto&& run, int times, int runs) {
        std::vector<double> t;
        for (int i = 0; i < times; ++i) {
            auto t0 = std::chrono::steady_clock::now();
            for (int r = 0; r < runs; ++r) benchmark::DoNotOptimize(run().data());
            t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
                        runs);
        }
        std::sort(t.begin(), t.end());
        return t[t.size() / 2];
    };
    std::vector<double> ratio, index_us, scan_us;
    std::vector<Hit> hits;  // caller-owned, as a program running many queries keeps it
    for (auto _ : state)
        for (const Query& q : queries) {
            const SetIndex& set = index.sets[static_cast<int>(q.set)];
            index_us.push_back(median_us(
                [&]() -> const std::vector<Hit>& {
                    run_query(set, q, hits);
                    return hits;
                },
                5, 10));
            scan_us.push_back(median_us(
                [&]() -> const std::vector<Hit>& {
                    scan_query(set, q, hits);
                    return hits;
                },
                3, 1));
            ratio.push_back(scan_us.back() / index_us.back());
        }
    for (auto* v : {&ratio, &index_us, &scan_us}) std::sort(v->begin(), v->end());
    state.counters["speedup_median"] = ratio[ratio.size() / 2];
    state.counters["speedup_lowest"] = ratio.front();
    state.counters["index_median_us"] = index_us[index_us.size() / 2];
    state.counters["scan_median_us"] = scan_us[scan_us.size() / 2];
}

void BM_IndexSize(benchmark::State& state) {
    const Index& index = paper_index();
    std::size_t bytes = 0;
    for (auto _ : state) bytes = encode_index(index).size();
    std::size_t segs = 0;
    for (const auto& s : index.sets) segs += s.segment_count();
    state.counters["bytes"] = static_cast<double>(bytes);
    state.counters["bytes_per_segment"] = static_cast<double>(bytes) / static_cast<double>(segs);
    state.counters["segments"] = static_cast<double>(segs);
    state.counters["peak_rss_mb"] = peak_rss_mb();  // the whole run, paper-scale database included
}

// 100 distinct motion templates, learned as a user would: for HDM05, each from 3 random
// examples of one of its classes (labels.tsv), the other classes' clips as negatives; for
// sim motion, from 3 random labelled takes of one action across the sessions.
const std::vector<Pattern>& search_templates() {
    static std::vector<Pattern> patterns = [] {
        const Corpus& c = corpus();
        std::map<std::string, std::vector<std::vector<PatternCode>>> by_class;  // every clip's columns
        auto columns_of = [](const LoadedMotion& m, int start, int end) {
            const auto codes = compute_features(m.poses, m.units);
            return decimate(
                std::span(codes).subspan(static_cast<std::size_t>(start), static_cast<std::size_t>(end - start)),
                decimation_for(m.poses.fps));
        };
        if (c.source == "hdm05") {
            const std::string dir = std::string(KINEDEX_SOURCE_DIR) + "/../shared/data/hdm05";
            std::map<std::string, std::string> class_of;  // file name -> class
            std::ifstream in(dir + "/labels.tsv");
            std::string line;
            std::getline(in, line);  // its header names the columns: path, ..., class, ...
            auto fields = [](const std::string& l) {
                std::vector<std::string> f;
                std::stringstream ss(l);
                for (std::string x; std::getline(ss, x, '\t');) f.push_back(x);
                return f;
            };
            const std::vector<std::string> header = fields(line);
            const auto column =
                static_cast<std::size_t>(std::find(header.begin(), header.end(), "class") - header.begin());
            while (std::getline(in, line))
                if (const auto f = fields(line); f.size() > column)
                    class_of[std::filesystem::path(f[0]).filename().string()] = f[column];
            for (const auto& m : c.motions)
                if (auto it = class_of.find(std::filesystem::path(m.motion.path).filename().string());
                    it != class_of.end())
                    by_class[it->second].push_back(columns_of(m, 0, m.poses.frames));
        } else {
            for (std::uint64_t seed = 1; seed <= 3; ++seed) {
                sim::Session t = sim::make_session(sim::spec_for_duration(sim::all_actions(), 60, seed + 100));
                LoadedMotion lm;
                lm.rig = map_rig(t.motion.skeleton, "sim");
                lm.poses = compute_poses(t.motion, lm.rig);
                lm.units = rest_body_units(t.motion.skeleton, lm.rig);
                for (const auto& l : t.labels)
                    by_class[sim::action_name(l.action)].push_back(columns_of(lm, l.start, l.end));
            }
        }
        std::mt19937 rng(5);
        constexpr int kExamples = 3, kNegatives = 3;  // negatives per other class
        std::vector<Pattern> out;
        std::vector<std::string> classes;
        for (const auto& [name, clips] : by_class)
            if (clips.size() >= 3) classes.push_back(name);
        for (int i = 0; i < 100 && !classes.empty(); ++i) {
            const std::string& cls = classes[static_cast<std::size_t>(i) % classes.size()];
            const auto& own = by_class[cls];
            std::vector<std::vector<PatternCode>> examples, negatives;
            for (int e = 0; e < kExamples; ++e) examples.push_back(own[rng() % own.size()]);
            for (const auto& [name, clips] : by_class)
                if (name != cls)
                    for (int n = 0; n < kNegatives; ++n) negatives.push_back(clips[rng() % clips.size()]);
            out.push_back(learn_pattern(cls + std::to_string(i), examples, negatives));
        }
        return out;
    }();
    return patterns;
}

// The reference the issue measures against: every template's streaming DTW fed every
// column of every motion, no pruning, no gate (the same hits: pruning drops only cells
// that cannot end within the threshold). A motion's columns are decoded once for all the
// templates, as search_library does. Returns the hits' count.
std::size_t plain_streaming_dtw(const Index& index, const std::vector<Pattern>& patterns) {
    std::vector<std::pair<const MotionTemplate*, MtMatcher>> matchers;
    for (const Pattern& p : patterns)
        if (const MotionTemplate* t = p.motion_template()) matchers.emplace_back(t, MtMatcher(*t));
    const bool any39 = std::any_of(matchers.begin(), matchers.end(),
                                   [](const auto& tm) { return tm.first->features == PatternFeatures::templates39; });
    std::size_t hits = 0;
    for (std::uint32_t m = 0; m < index.motions.size(); ++m) {
        const int k = decimation_for(index.motions[m].fps);
        const std::vector<PatternCode> columns31 = decimate(frames_of(index, m), k),
                                       columns39 = any39 ? decimate(template_frames_of(index, m), k)
                                                         : std::vector<PatternCode>{};
        for (auto& [t, matcher] : matchers) {
            const std::vector<PatternCode>& columns =
                t->features == PatternFeatures::templates39 ? columns39 : columns31;
            matcher.reset();
            FiringRule rule{t->threshold};
            PatternHit hit;
            for (std::size_t c = 0; c < columns.size(); ++c) {
                std::int64_t start;
                const float d = matcher.push(columns[c], start);
                hits += rule.fires(d, start, static_cast<std::int64_t>(c), static_cast<std::int64_t>(c) * k, k, hit);
            }
        }
    }
    return hits;
}

// 100 distinct motion templates searched over the paper-scale index (search_library, as
// `kinedex search` does): Arg 0 gated by their keyframes, found from the index's lists;
// Arg 1 exhaustive (pruned: a template's DTW sleeps where no match can begin); Arg 2 the
// plain streaming DTW, side by side. The gated run also counts the exhaustive hits it
// keeps (same pattern, motion and fire frame). Every run reports the least work any gate
// could do (least_work.hpp): dtw_columns, a template's DTW fed every column, over
// least_columns, the columns of the real matches, is the most a prefilter could save.
void BM_SearchTemplates(benchmark::State& state) {
    const Index& index = paper_index();
    const std::vector<Pattern>& patterns = search_templates();
    static const std::vector<LibraryHit> reference = search_library(index, patterns, TemplateGating::exhaustive);
    const auto gating = state.range(0) ? TemplateGating::exhaustive : TemplateGating::keyframes;
    std::vector<LibraryHit> hits;
    std::size_t found = 0;
    for (auto _ : state) {
        if (state.range(0) == 2) {
            found = plain_streaming_dtw(index, patterns);
        } else {
            hits = search_library(index, patterns, gating);
            found = hits.size();
        }
    }
    state.counters["patterns"] = static_cast<double>(patterns.size());
    state.counters["hits"] = static_cast<double>(found);
    state.counters["db_frames"] = static_cast<double>(index.frames());
    if (state.range(0) == 0) {
        auto key = [](const LibraryHit& h) { return std::tuple(h.pattern, h.motion, h.fire); };
        std::set<std::tuple<std::size_t, std::uint32_t, std::int32_t>> got;
        for (const LibraryHit& h : hits) got.insert(key(h));
        std::size_t kept = 0;
        for (const LibraryHit& h : reference) kept += got.count(key(h));
        state.counters["exhaustive_hits"] = static_cast<double>(reference.size());
        state.counters["hits_kept"] = static_cast<double>(kept);
        state.counters["recall_loss"] = reference.empty() ? 0 : 1.0 - static_cast<double>(kept) / reference.size();
    }
    std::map<std::pair<std::size_t, std::uint32_t>, std::vector<std::pair<std::int64_t, std::int64_t>>> spans;
    for (const LibraryHit& h : reference) {
        const int k = decimation_for(index.motions[h.motion].fps);
        spans[{h.pattern, h.motion}].push_back({h.start / k, h.fire / k});
    }
    std::int64_t least = 0, all = 0;
    for (auto& [key, list] : spans) least += bench::covered_columns(std::move(list));
    for (const IndexedMotion& m : index.motions) {
        const int k = decimation_for(m.fps);
        all += (m.frames + k - 1) / k;
    }
    all *= static_cast<std::int64_t>(patterns.size());
    state.counters["dtw_columns"] = static_cast<double>(all);
    state.counters["least_columns"] = static_cast<double>(least);
    state.SetLabel(corpus().source);
}

// Parsing a BVH of about 2 MB held in memory (a sim/ session written as BVH).
void BM_ParseBvh(benchmark::State& state) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 28, 3));
    const std::string text = format_bvh(s.motion);
    for (auto _ : state) {
        Motion m = parse_bvh("bench.bvh", text);
        benchmark::DoNotOptimize(m.channels.data());
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
    state.counters["file_bytes"] = static_cast<double>(text.size());
}

// The same on two cores: the frame lines cut in two, as `kinedex replay` reads a file.
void BM_ParseBvhTwoCores(benchmark::State& state) {
    sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 28, 3));
    const std::string text = format_bvh(s.motion);
    for (auto _ : state) {
        Motion m = parse_bvh("bench.bvh", text, drivers::run_jobs_on_threads);
        benchmark::DoNotOptimize(m.channels.data());
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}

// Parsing the AMC files of HDM05 held in memory, skeletons given (the text part of
// indexing from files, on one core).
void BM_ParseAmc(benchmark::State& state) {
    const Corpus& c = corpus();
    if (c.source != "hdm05") {
        state.SkipWithError("needs ../shared/data (AMC files)");
        return;
    }
    std::vector<std::pair<std::string, const Skeleton*>> texts;
    std::size_t bytes = 0, frames = 0;
    for (const auto& m : c.motions) {
        texts.emplace_back(read_file(m.motion.path), &m.motion.skeleton);
        bytes += texts.back().first.size();
        frames += static_cast<std::size_t>(m.motion.frames);
    }
    for (auto _ : state)
        for (const auto& [text, sk] : texts) {
            Motion m = parse_amc("bench.amc", text, *sk);
            benchmark::DoNotOptimize(m.channels.data());
        }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
    state.counters["frames_per_s"] =
        benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_ParseBvh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseBvhTwoCores)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ParseAmc)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IndexBuildFromPositions)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_ForwardKinematics)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_IndexBuildFromFiles)->Unit(benchmark::kMillisecond)->Iterations(60)->UseRealTime();
BENCHMARK(BM_Query<false>)
    ->Name("BM_IndexQuery")
    ->ArgsProduct({{5, 10, 20}, {0}})
    ->Args({10, 2})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Query<true>)
    ->Name("BM_ScanQuery")
    ->ArgsProduct({{5, 10, 20}, {0}})
    ->Args({10, 2})
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(40);
BENCHMARK(BM_IndexVsScan)->Arg(5)->Arg(10)->Arg(20)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IndexSize)->Iterations(1);
BENCHMARK(BM_SearchTemplates)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace kinedex

BENCHMARK_MAIN();
