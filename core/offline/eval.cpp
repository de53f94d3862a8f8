#include "kinedex/core/offline/eval.hpp"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <chrono>
#include <exception>
#include <functional>
#include <mutex>
#include <set>

#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_kind_choice.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/segment_pattern_learning.hpp"
#include "kinedex/core/offline/segment_pattern_search.hpp"

namespace kinedex {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One class in one fold.
struct Task {
    std::size_t fold = 0;
    std::string cls;
    bool learned = false;  // the training actors had examples of the class
    Counts held_out, on_train, peer, segments;
    GateLoss loss;
    std::string chosen, why;
    char segment_set = '-';
    bool has_segments = false;
    std::vector<bool> found;  // per held-out clip
    double learn_s = 0, search_s = 0, peer_s = 0, segments_s = 0;
};

// A segment pattern of class `cls` learned from `train` (its other classes as negatives)
// in each index set; the set whose pattern finds the most training examples and the fewest
// negatives is kept (`set` its initial), and the clips of `test` it finds are counted.
Counts segments_found(const std::string& cls, std::span<const EvalClip> clips, const std::vector<std::size_t>& train,
                      const std::vector<std::size_t>& test, char& set) {
    std::vector<std::vector<FrameCodes>> ex, neg;
    for (std::size_t i : train) (clips[i].cls == cls ? ex : neg).push_back(clips[i].codes);
    Counts counts;
    if (ex.empty() || test.empty()) return counts;
    const double fps = clips[train[0]].fps;
    SegmentLearning found;
    const SegmentPattern best = learn_segment_pattern_in_sets(ex, neg, fps, every_index_set(), 2, found);
    set = kSetNames[static_cast<int>(best.set)][0];
    std::vector<std::vector<FrameCodes>> test_codes;
    for (std::size_t i : test) test_codes.push_back(clips[i].codes);
    const std::vector<bool> hit = clips_hit(best, test_codes, fps);
    for (std::size_t i = 0; i < test.size(); ++i) counts.add(hit[i], clips[test[i]].cls == cls);
    return counts;
}

void run_task(Task& task, std::span<const EvalClip> clips, const std::vector<std::size_t>& train,
              const std::vector<std::size_t>& test, const EvalOptions& options, const EvalPeer* peer, bool one_rate,
              AveragedTemplates& averaged) {
    std::vector<LearnClip> examples, negatives;
    for (std::size_t i : train) {
        const EvalClip& c = clips[i];
        const LearnClip clip{&c.columns, c.actor, c.codes, c.fps};
        if (c.cls == task.cls)
            examples.push_back(clip);
        else if (!options.examples_only)
            negatives.push_back(clip);
    }
    if (examples.empty()) return;
    task.learned = true;
    auto t0 = Clock::now();
    Pattern pattern;
    KindChoice choice;
    LearnPatternJob learn;
    learn.name = task.cls;
    learn.examples = examples;
    learn.negatives = negatives;
    learn.options.features = options.features;
    learn.choose_kind = options.choose_kind;
    learn.averaged = &averaged;
    learn.pattern = &pattern;
    learn.choice = &choice;
    learn.Run();
    task.chosen = choice.name();
    task.why = choice.why;
    task.learn_s = since(t0);
    t0 = Clock::now();
    if (const MotionTemplate* mt = pattern.motion_template()) {
        const MotionTemplate& t = *mt;
        const auto set = static_cast<std::size_t>(t.features);
        for (std::size_t i : test) {
            const EvalClip& c = clips[i];
            const std::vector<PatternHit> hits = search_pattern(t, c.frames[set], c.fps);
            task.found.push_back(!hits.empty());
            task.held_out.add(!hits.empty(), c.cls == task.cls);
            task.loss.add(hits, search_pattern(t, c.frames[set], c.fps, TemplateGating::keyframes));
        }
        for (std::size_t i : train)
            task.on_train.add(!search_pattern(t, clips[i].frames[set], clips[i].fps).empty(), clips[i].cls == task.cls);
    } else {
        // A segment pattern (learn chose it): searched as `kinedex search` and the live bank
        // fire it, in each clip's segments.
        const SegmentPattern& sp = *pattern.segment_pattern();
        auto found_in = [&](const std::vector<std::size_t>& which) {
            std::vector<std::vector<FrameCodes>> codes;
            for (std::size_t i : which) codes.push_back(clips[i].codes);
            return clips_hit(sp, codes, clips[which.front()].fps);
        };
        if (!test.empty()) task.found = found_in(test);
        for (std::size_t j = 0; j < test.size(); ++j) task.held_out.add(task.found[j], clips[test[j]].cls == task.cls);
        const std::vector<bool> on_train = found_in(train);
        for (std::size_t j = 0; j < train.size(); ++j) task.on_train.add(on_train[j], clips[train[j]].cls == task.cls);
    }
    task.search_s = since(t0);
    if (one_rate && options.segments) {
        t0 = Clock::now();
        task.segments = segments_found(task.cls, clips, train, test, task.segment_set);
        task.has_segments = true;
        task.segments_s = since(t0);
    }
    if (peer) {
        t0 = Clock::now();
        const std::vector<bool> found = peer->found(task.cls, train, test);
        for (std::size_t i = 0; i < test.size(); ++i) task.peer.add(found[i], clips[test[i]].cls == task.cls);
        task.peer_s = since(t0);
    }
}

void append(std::string& list, const std::string& item) {
    list += (list.empty() ? "" : " ") + item;
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

}  // namespace

double mean_f1(const std::map<std::string, Counts>& m) {
    double s = 0;
    for (const auto& [c, k] : m) s += k.f1();
    return m.empty() ? 0 : s / static_cast<double>(m.size());
}

std::optional<std::string> left_right_twin(const std::string& cls) {
    const std::string l = lower(cls);
    for (const auto& [from, to] : {std::pair{"left", "right"}, std::pair{"right", "left"}})
        if (const auto at = l.find(from); at != std::string::npos) {
            std::string twin = to;
            if (std::isupper(static_cast<unsigned char>(cls[at]))) twin[0] = static_cast<char>(std::toupper(twin[0]));
            return cls.substr(0, at) + twin + cls.substr(at + std::string_view(from).size());
        }
    return std::nullopt;
}

bool EvalJob::Validate() const {
    return !clips.empty() && results != nullptr;
}

void EvalJob::Run() const {
    assert(Validate());
    EvalResults& r = *results;
    r = {};
    std::set<std::string> actors, classes;
    for (const EvalClip& c : clips) actors.insert(c.actor), classes.insert(c.cls);
    r.folds = actors.size(), r.clips = clips.size(), r.classes = classes.size();
    // Segment patterns are learned from clips at one rate (their segments are in frames).
    const bool one_rate =
        std::all_of(clips.begin(), clips.end(), [&](const EvalClip& c) { return c.fps == clips[0].fps; });
    if (peer) {
        peer->prepare(clips, run_jobs);
        r.peer_name = peer->name();
    }
    const std::vector<std::string> folds(actors.begin(), actors.end());
    std::vector<std::vector<std::size_t>> train(folds.size()), test(folds.size());
    for (std::size_t f = 0; f < folds.size(); ++f)
        for (std::size_t i = 0; i < clips.size(); ++i) (clips[i].actor == folds[f] ? test : train)[f].push_back(i);
    std::vector<Task> tasks;
    for (std::size_t f = 0; f < folds.size(); ++f)
        for (const std::string& cls : classes) {
            const auto& only = options.only_classes;
            if (!only.empty() && std::find(only.begin(), only.end(), cls) == only.end()) continue;
            Task& t = tasks.emplace_back();
            t.fold = f, t.cls = cls;
        }
    AveragedTemplates averaged;  // shared by the folds: the same examples give the same template
    std::mutex progress_mutex;
    std::size_t done = 0;
    std::vector<std::exception_ptr> errors(tasks.size());
    std::vector<std::function<void()>> jobs;
    // The longest first (learning grows with the class's examples), so that no core idles
    // at the end on one long job.
    std::vector<std::size_t> order(tasks.size());
    std::vector<std::size_t> weight(tasks.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        order[i] = i;
        for (std::size_t c : train[tasks[i].fold]) weight[i] += clips[c].cls == tasks[i].cls;
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return weight[a] > weight[b]; });
    for (std::size_t i : order)
        jobs.emplace_back([&, i] {
            try {
                run_task(tasks[i], clips, train[tasks[i].fold], test[tasks[i].fold], options, peer, one_rate, averaged);
            } catch (...) {
                errors[i] = std::current_exception();
            }
            if (progress) {
                const std::lock_guard lock(progress_mutex);
                progress(++done, tasks.size());
            }
        });
    if (run_jobs)
        run_jobs(jobs);
    else
        for (const auto& j : jobs) j();
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
    for (const std::string& held : folds) r.per_fold.emplace_back().held = held;
    for (const Task& t : tasks) {
        if (!t.learned) continue;
        EvalFold& f = r.per_fold[t.fold];
        f.held_out[t.cls] = t.held_out;
        f.on_train[t.cls] = t.on_train;
        f.loss += t.loss;
        r.mt[t.cls] += t.held_out;
        append(r.chosen[t.cls], t.chosen);
        r.why[t.cls].push_back(t.why);
        if (t.has_segments) {
            r.segments[t.cls] += t.segments;
            append(r.segment_sets[t.cls], std::string(1, t.segment_set));
        }
        if (peer) r.peer[t.cls] += t.peer;
        if (const auto twin = left_right_twin(t.cls); twin && classes.count(*twin))
            for (std::size_t i = 0; i < t.found.size(); ++i)
                if (clips[test[t.fold][i]].cls == *twin) r.left_right_clips++, r.left_right_hits += t.found[i];
        r.learn_s += t.learn_s, r.search_s += t.search_s, r.peer_s += t.peer_s, r.segments_s += t.segments_s;
    }
}

}  // namespace kinedex
