// The labelled clips `kinedex eval` evaluates, read once: per clip its performer (the
// labels' actor) and class, and everything the evaluation learns and searches from, each
// computed once per clip: every frame's code and the template columns in every candidate
// feature set, the 31 per frame (segment patterns), and the clip's poses (the peers').
#pragma once
#include <string>
#include <vector>

#include "kinedex/core/offline/jobs.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/features.hpp"

namespace kinedex {

struct EvalClip {
    std::string path, actor, cls;
    int start = 0, end = -1;  // frames of the file (end exclusive; -1: to its end)
    double fps = 120;
    std::vector<std::vector<PatternCode>> frames;  // per feature set (ClipColumns' order): every frame's code
    ClipColumns columns;                           // the same decimated to the template rate
    std::vector<FrameCodes> codes;                 // every frame's 31 features
    Poses poses;                                   // the clip's frames
    BodyUnits units;
};

// The clips of the labels files: HDM05's layout (one TSV with columns path, actor and class,
// whole files, paths relative to `dir`) or `kinedex sim`'s (one NAME.labels.tsv per session,
// each session an actor). Each motion file is read once (on `run_jobs`), its features
// computed over the whole file and cut to each of its clips. Throws InputError naming the
// file and line of anything it cannot read.
std::vector<EvalClip> read_eval_clips(const std::string& dir, const std::vector<std::string>& labels,
                                      const RunJobs& run_jobs);

// The labels files of a directory: DIR/labels.tsv, else every DIR/*.labels.tsv in name order.
std::vector<std::string> labels_files_of(const std::string& dir);

}  // namespace kinedex
