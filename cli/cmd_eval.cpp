// kinedex eval DIR [--labels FILE] [--json] [--threads N]: leave-one-actor-out retrieval on a
// labelled directory (a TSV with columns path, actor and class, relative to DIR; HDM05's
// labels.tsv). The evaluation is core's (core/offline/eval.hpp): per fold, every class's
// pattern learned from the other actors as `kinedex learn` learns it, every clip of the
// held-out actor searched. Here: the options, and the table.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "cli/progress.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/eval.hpp"
#include "kinedex/core/offline/eval_clips.hpp"
#include "kinedex/core/offline/eval_peer.hpp"
#include "kinedex/core/offline/job_pool.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex::cli {
namespace {

nlohmann::json counts_json(const Counts& k) {
    return {
        {"precision", k.precision()}, {"recall", k.recall()}, {"f1", k.f1()}, {"tp", k.tp}, {"fp", k.fp}, {"fn", k.fn}};
}

nlohmann::json loss_json(const GateLoss& l) {
    return {{"exhaustive_hits", l.hits},   {"hits_kept", l.hits_kept},   {"hit_recall_loss", l.hit_loss()},
            {"exhaustive_clips", l.clips}, {"clips_kept", l.clips_kept}, {"clip_recall_loss", l.clip_loss()}};
}

// Müller & Röder, SCA 2006 (spec §9.1): motion-template retrieval on their own evaluation
// database, the best of their six thresholds per class (so chosen on the test set). P, R
// and F1 from their hit counts; their classes are not always ours (hopping on the right
// leg against on both legs, the right foot's kick against the left's).
struct Sca06Row {
    const char* ours;
    const char* theirs;
    double tau, precision, recall, f1;
};
constexpr Sca06Row kSca06[] = {
    {"elbowToKnee1RepsLelbowStart", "ElbowToKnee", 0.06, 13.0 / 13, 13.0 / 13, 1.000},
    {"hopBothLegs1hops", "HopRLeg", 0.04, 21.0 / 22, 21.0 / 21, 0.977},
    {"lieDownFloor", "LieDownFloor", 0.08, 9.0 / 9, 9.0 / 10, 0.947},
    {"kickLFront1Reps", "KickFrontRFoot", 0.04, 12.0 / 26, 12.0 / 15, 0.585},
};

// What the table's features column says: the set given, or learn's choice.
std::string features_text(std::optional<PatternFeatures> features, bool examples_only) {
    const std::string how = examples_only ? ", learned from examples alone" : ", the other classes as negatives";
    if (features) return std::string(feature_set_name(*features)) + how;
    return "as kinedex learn chooses them from the training actors (set and region per class and fold)" + how;
}

std::string eval_json(const EvalResults& r, std::optional<PatternFeatures> features, bool examples_only,
                      double read_s) {
    nlohmann::json j;
    for (const auto& [c, k] : r.mt) {
        j["classes"][c] = counts_json(k);
        j["classes"][c]["feature_sets"] = r.chosen.at(c);
        j["classes"][c]["learn_choices"] = r.why.at(c);
        if (r.peer.count(c)) j["classes"][c]["dtw_f1"] = r.peer.at(c).f1();
    }
    for (const auto& [c, k] : r.segments) {
        j["segment_patterns"][c] = counts_json(k);
        j["segment_patterns"][c]["sets"] = r.segment_sets.at(c);
    }
    if (!r.segments.empty()) j["segment_patterns_mean_f1"] = mean_f1(r.segments);
    for (const Sca06Row& row : kSca06)
        if (r.mt.count(row.ours))
            j["sca06"][row.ours] = {{"class", row.theirs},
                                    {"tau", row.tau},
                                    {"precision", row.precision},
                                    {"recall", row.recall},
                                    {"f1", row.f1}};
    j["mean_f1"] = mean_f1(r.mt);
    if (!r.peer.empty()) j["dtw_mean_f1"] = mean_f1(r.peer);
    j["left_right_hits"] = r.left_right_hits;
    j["left_right_clips"] = r.left_right_clips;
    // Whether the thresholds carry over to performers the pattern has not seen.
    // Per class too: which classes fail a fold, and whether by recall or precision.
    for (const EvalFold& f : r.per_fold) {
        nlohmann::json fold = {{"held_out_actor", f.held},
                               {"train_mean_f1", mean_f1(f.on_train)},
                               {"held_out_mean_f1", mean_f1(f.held_out)},
                               {"keyframes", loss_json(f.loss)}};
        for (const auto& [c, k] : f.held_out) fold["held_out_classes"][c] = counts_json(k);
        for (const auto& [c, k] : f.on_train) fold["train_classes"][c] = counts_json(k);
        j["generalization"].push_back(fold);
    }
    GateLoss all;
    for (const EvalFold& f : r.per_fold) all += f.loss;
    j["keyframes"] = loss_json(all);
    j["folds"] = r.folds;
    j["features"] = features ? std::string(feature_set_name(*features)) : "chosen per class as kinedex learn does";
    j["examples_only"] = examples_only;
    j["rate_hz"] = kTemplateRate;
    j["gray_delta"] = LearnOptions{}.gray_delta;
    j["seconds"] = {{"kinedex_learn", r.learn_s},
                    {"kinedex_search", r.search_s},
                    {"dtw", r.peer_s},
                    {"segment_patterns", r.segments_s},
                    {"read_features", read_s}};
    return j.dump() + "\n";
}

std::string eval_text(const EvalResults& r, std::optional<PatternFeatures> features, bool examples_only) {
    std::string out = fmt::format("leave-one-actor-out over {} actors, {} clips, {} classes, 30 Hz; features: {}\n",
                                  r.folds, r.clips, r.classes, features_text(features, examples_only));
    // Segment patterns (learned from the same examples, in the index set that suits the
    // training actors best) side by side.
    auto segment_f1 = [&](const std::string& c) {
        return r.segments.count(c) ? fmt::format("{:.3f} ({})", r.segments.at(c).f1(), r.segment_sets.at(c))
                                   : std::string("-");
    };
    auto peer_f1 = [&](const std::string& c) {
        return r.peer.count(c) ? fmt::format("{:.3f}", r.peer.at(c).f1()) : std::string("-");
    };
    // The sets column as wide as its widest entry (a subset of columns is named "20c13").
    std::size_t sets_width = 20;
    for (const auto& [c, sets] : r.chosen) sets_width = std::max(sets_width, sets.size());
    out += fmt::format("  {:<30} {:>6} {:>6} {:>6}   {:>7}   {:<{}}   {}\n", "class", "P", "R", "F1",
                       (r.peer_name.empty() ? "peer" : r.peer_name) + " F1", "sets (per fold)", sets_width,
                       "segment patterns F1 (sets)");
    for (const auto& [c, k] : r.mt)
        out += fmt::format("  {:<30} {:>6.3f} {:>6.3f} {:>6.3f}   {:>7}   {:<{}}   {}\n", c, k.precision(), k.recall(),
                           k.f1(), peer_f1(c), r.chosen.at(c), sets_width, segment_f1(c));
    out += fmt::format("  {:<30} {:>6} {:>6} {:>6.3f}   {:>7}   {:<{}}   {}\n", "mean", "", "", mean_f1(r.mt),
                       r.peer.empty() ? "-" : fmt::format("{:.3f}", mean_f1(r.peer)), "", sets_width,
                       r.segments.empty() ? "-" : fmt::format("{:.3f}", mean_f1(r.segments)));
    if (r.left_right_clips > 0)
        out += fmt::format(
            "left/right: {} hits of a pattern of a left class on the held-out clips of its right twin or the reverse "
            "(of {} such clips searched)\n",
            r.left_right_hits, r.left_right_clips);
    out += "per fold, the motion templates' mean F1 on the actors they were learned from and on the one held out:\n";
    GateLoss all;
    for (const EvalFold& f : r.per_fold) {
        out += fmt::format("  held out {:<10} training actors {:.3f}   held-out actor {:.3f}\n", f.held,
                           mean_f1(f.on_train), mean_f1(f.held_out));
        all += f.loss;
    }
    out +=
        "the keyframe gate against the exhaustive DTW, per fold on the held-out actor (hits kept at their frame; "
        "clips found):\n";
    auto loss_line = [](const GateLoss& l) {
        return fmt::format("{} of {} hits ({:.2f} % lost), {} of {} clips ({:.2f} % lost)", l.hits_kept, l.hits,
                           100 * l.hit_loss(), l.clips_kept, l.clips, 100 * l.clip_loss());
    };
    for (const EvalFold& f : r.per_fold) out += fmt::format("  held out {:<10} {}\n", f.held, loss_line(f.loss));
    out += fmt::format("  {:<19} {}\n", "all folds", loss_line(all));
    out += fmt::format(
        "  time (work summed over threads): kinedex learn {:.2f} s, search {:.2f} s; {} peer {:.2f} s; segment "
        "patterns {:.2f} s\n",
        r.learn_s, r.search_s, r.peer_name, r.peer_s, r.segments_s);
    std::string sca;
    for (const Sca06Row& row : kSca06)
        if (r.mt.count(row.ours)) {
            const Counts& k = r.mt.at(row.ours);
            sca += fmt::format(
                "  {:<30} {:>6.3f} {:>6.3f} {:>6.3f}   SCA'06 {} (tau {:.2f}): P {:.3f} R {:.3f} F1 {:.3f}\n", row.ours,
                k.precision(), k.recall(), k.f1(), row.theirs, row.tau, row.precision, row.recall, row.f1);
        }
    if (!sca.empty())
        out +=
            "side by side with SCA'06 (their database, their best threshold per class, chosen on their test set):\n" +
            sca;
    return out;
}

int run_eval(const std::string& dir, std::vector<std::string> labels, bool json,
             std::optional<PatternFeatures> features, bool examples_only, bool choose_kind, unsigned threads,
             const std::vector<std::string>& only_classes, bool beside) {
    if (labels.empty()) labels = labels_files_of(dir);
    if (labels.empty()) throw InputError(dir + ": no labels.tsv, and no sim labels files (*.labels.tsv)");
    const RunJobs run_jobs = jobs_on_threads(threads);
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<EvalClip> clips = read_eval_clips(dir, labels, run_jobs);
    const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const std::string& c : only_classes)
        if (std::none_of(clips.begin(), clips.end(), [&](const EvalClip& k) { return k.cls == c; }))
            throw InputError("--class " + c + ": no clip of that class in the labels");
    const std::unique_ptr<EvalPeer> peer = beside ? grt_dtw_peer() : nullptr;
    EvalResults r;
    EvalJob job;
    job.clips = clips;
    job.options.features = features;
    job.options.examples_only = examples_only;
    job.options.choose_kind = choose_kind;
    job.options.only_classes = only_classes;
    job.options.segments = beside;
    job.peer = peer.get();
    job.run_jobs = run_jobs;
    job.results = &r;
    std::set<std::string> actors;
    for (const EvalClip& c : clips) actors.insert(c.actor);
    Progress progress("folds", actors.size());
    job.progress = [&](std::size_t done, std::size_t total) { progress.update(done * actors.size() / total); };
    job.Run();
    print_all(json ? eval_json(r, features, examples_only, read_s) : eval_text(r, features, examples_only));
    return 0;
}

}  // namespace

Command add_eval_command(CLI::App& app) {
    auto dir = std::make_shared<std::string>();
    auto labels = std::make_shared<std::vector<std::string>>();
    auto json = std::make_shared<bool>(false);
    auto examples_only = std::make_shared<bool>(false);
    auto features = std::make_shared<std::string>("auto");
    CLI::App* cmd =
        app.add_subcommand("eval", "Leave-one-actor-out evaluation of learned patterns on a labelled directory");
    cmd->add_option("DIR", *dir, "Directory of clips (paths in the labels file are relative to it)")->required();
    cmd->add_option("--labels", *labels,
                    "TSV with columns path, actor, class (default DIR/labels.tsv); or sim's labels files, one per "
                    "session, each session an actor (default: DIR/*.labels.tsv)");
    cmd->add_flag("--json", *json, "Print one JSON object");
    cmd->add_flag("--examples-only", *examples_only,
                  "Learn the templates from their examples alone, without the other classes as negatives (the "
                  "threshold from the examples' own spread), as a user with a few takes of one gesture does");
    cmd->add_option("--features", *features,
                    "Feature set of the patterns: relational31, templates39, directional51, gestures20, gait11, "
                    "gait12, gestures22, or auto "
                    "(as kinedex learn chooses: per class, from the training actors)")
        ->check(CLI::IsMember(
            {"auto", "relational31", "templates39", "directional51", "gestures20", "gait11", "gait12", "gestures22"}));
    auto kind = std::make_shared<std::string>("template");
    cmd->add_option("--kind", *kind,
                    "Kind of the patterns: template (the default, as kinedex learn's) or auto (as kinedex learn "
                    "--kind auto chooses it per class, a template or a segment pattern)")
        ->check(CLI::IsMember({"auto", "template"}));
    auto threads = std::make_shared<unsigned>(all_cores());
    cmd->add_option("--threads", *threads,
                    "Threads for the folds and classes (default: every core); the results do "
                    "not depend on it")
        ->check(CLI::Range(1u, 256u));
    auto only_classes = std::make_shared<std::vector<std::string>>();
    cmd->add_option("--class", *only_classes,
                    "Evaluate only this class (repeat for more); the other classes' clips are still negatives and "
                    "searched");
    auto no_beside = std::make_shared<bool>(false);
    cmd->add_flag("--no-beside", *no_beside,
                  "Leave out the columns beside the patterns learn writes (the DTW peer and the segment patterns), "
                  "to measure faster");
    return {cmd, [dir, labels, json, features, examples_only, kind, threads, only_classes, no_beside] {
                return run_eval(*dir, *labels, *json, parse_pattern_features(*features), *examples_only,
                                *kind == "auto", *threads, *only_classes, !*no_beside);
            }};
}

}  // namespace kinedex::cli
