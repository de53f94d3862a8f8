// `kinedex eval`'s evaluation: leave-one-actor-out over labelled clips. Per fold and class
// a pattern is learned from the other actors' clips exactly as `kinedex learn` learns it
// with its defaults (pattern_choice.hpp: the class's clips as examples, performers their
// actors, the other classes as negatives), and every clip of the held-out actor is
// searched; a clip is found when the pattern hits it. Beside it, segment patterns learned
// from the same examples and a peer method (eval_peer.hpp). Folds and classes are jobs on
// the caller's RunJobs; the results do not depend on how many run at once.
#pragma once
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kinedex/core/offline/eval_clips.hpp"
#include "kinedex/core/offline/eval_counts.hpp"
#include "kinedex/core/offline/eval_peer.hpp"
#include "kinedex/core/offline/jobs.hpp"

namespace kinedex {

struct EvalOptions {
    std::optional<PatternFeatures> features;  // one set for every class; none: learn's choice
    bool examples_only = false;               // learned without negatives
    bool segments = true;                     // segment patterns beside (clips at one rate only)
    bool choose_kind = true;                  // learn's choice of kind; false: templates only
    std::vector<std::string> only_classes;    // evaluate these classes alone (every clip still searched); empty: all
};

// One fold's motion templates, per class: on the held-out actor, and on the training
// actors they were learned from.
struct EvalFold {
    std::string held;
    std::map<std::string, Counts> held_out, on_train;
    GateLoss loss;  // the keyframe gate's, on the held-out actor
};

struct EvalResults {
    std::map<std::string, Counts> mt, peer, segments;
    std::vector<EvalFold> per_fold;
    std::map<std::string, std::string> chosen;            // per class, learn's choice in each fold: "39 31u 39"
    std::map<std::string, std::string> segment_sets;      // per class, the index set of each fold: "l u l"
    std::map<std::string, std::vector<std::string>> why;  // per class and fold, learn's line
    // Hits of a pattern whose class names "left" on held-out clips of the class named the
    // same with "right", and the reverse; and how many such clips were searched.
    int left_right_hits = 0, left_right_clips = 0;
    std::size_t folds = 0, clips = 0, classes = 0;
    std::string peer_name;
    // Seconds of work, summed over the jobs.
    double learn_s = 0, search_s = 0, peer_s = 0, segments_s = 0;
};

double mean_f1(const std::map<std::string, Counts>& m);

// Inputs: the clips, options, the peer (none: no peer column; prepared by the job) and a
// way to run jobs (empty: one after another); output (caller-owned): the results.
struct EvalJob {
    std::span<const EvalClip> clips;
    EvalOptions options;
    EvalPeer* peer = nullptr;
    RunJobs run_jobs;
    // Optional: told after each fold-and-class job how many of how many are done (from
    // one thread at a time).
    std::function<void(std::size_t done, std::size_t total)> progress;
    EvalResults* results = nullptr;

    bool Validate() const;  // clips, and a place for the results
    void Run() const;
};

// The class whose name is `cls` with "left" and "right" exchanged (none without either).
std::optional<std::string> left_right_twin(const std::string& cls);

}  // namespace kinedex
