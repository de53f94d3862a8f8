// kinedex eval DIR [--labels FILE] [--json]: leave-one-actor-out retrieval on a labelled
// directory (a TSV with columns path, actor and class, relative to DIR; HDM05's labels.tsv).
// Per fold: learn one pattern per class from the other actors (their other classes as
// negatives for the threshold), search every clip of the held-out actor, and count a clip
// as found when the pattern hits it. Side by side: subsequence DTW on joint positions.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/dtw_peer.hpp"
#include "cli/library.hpp"
#include "cli/progress.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/labels.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/segment_pattern_learning.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/segment_pattern.hpp"
#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex::cli {
namespace {

struct Clip {
    std::string path, actor, cls;
    int start = 0, end = -1;  // frames of the file (end exclusive; -1: to its end)
    // Per feature set (PatternFeatures): every frame's code, and every k-th (30 Hz).
    std::array<std::vector<PatternCode>, 2> frames, columns;
    double fps = 120;
    std::vector<PoseVector> poses;  // 30 Hz normalized, for the DTW peer
    std::vector<FrameCodes> codes;  // every frame's 31 features, for segment patterns
};

std::vector<Clip> read_labels(const std::string& dir, const std::string& labels) {
    std::ifstream in(labels);
    if (!in) throw InputError(labels + ": cannot open labels file");
    std::string line;
    std::getline(in, line);
    std::vector<std::string> header;
    {
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, '\t');) header.push_back(c);
    }
    auto col = [&](const char* name) {
        for (std::size_t i = 0; i < header.size(); ++i)
            if (header[i] == name) return static_cast<int>(i);
        throw InputError(labels + ":1: no column '" + std::string(name) + "' (need path, actor, class)");
    };
    const int cp = col("path"), ca = col("actor"), cc = col("class");
    std::vector<Clip> clips;
    for (std::size_t n = 2; std::getline(in, line); ++n) {
        if (line.empty()) continue;
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, '\t');) f.push_back(c);
        if (static_cast<int>(f.size()) <= std::max({cp, ca, cc})) fail_at_line(labels, n, "too few columns");
        clips.push_back({dir + "/" + f[cp], f[ca], f[cc], 0, -1, {}, {}, 120, {}, {}});
    }
    return clips;
}

// `kinedex sim`'s labels files, one session each: each session counts as an actor (a
// performer of its own), its labelled ranges as clips.
std::vector<Clip> read_sim_labels(const std::vector<std::string>& files) {
    std::vector<Clip> clips;
    for (const std::string& labels : files) {
        const std::string actor = std::filesystem::path(labels).filename().string();
        for (const LabelledClip& l : kinedex::read_labels(labels)) {
            const kinedex::Clip c = parse_clip(l.clip);
            clips.push_back({c.file, actor, l.label, c.start, c.end.value_or(-1), {}, {}, 120, {}, {}});
        }
    }
    return clips;
}

// The header's first column: "action" in sim's labels files.
bool is_sim_labels(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    return line.rfind("action\t", 0) == 0;
}

struct Counts {
    int tp = 0, fp = 0, fn = 0;
    void add(bool found, bool relevant) {
        if (found && relevant)
            ++tp;
        else if (found)
            ++fp;
        else if (relevant)
            ++fn;
    }
    double precision() const { return tp + fp ? static_cast<double>(tp) / (tp + fp) : 0; }
    double recall() const { return tp + fn ? static_cast<double>(tp) / (tp + fn) : 0; }
    double f1() const { return 2.0 * tp / std::max(1, 2 * tp + fp + fn); }
    nlohmann::json json() const {
        return {{"precision", precision()}, {"recall", recall()}, {"f1", f1()}, {"tp", tp}, {"fp", fp}, {"fn", fn}};
    }
    Counts& operator+=(const Counts& o) {
        tp += o.tp, fp += o.fp, fn += o.fn;
        return *this;
    }
};

// What the keyframe gate loses against the exhaustive DTW (the reference it is measured
// by): the exhaustive search's hits, and how many of them the gated search also fires
// (same frame); the clips it finds, and how many of them the gated search also finds.
struct GateLoss {
    std::int64_t hits = 0, hits_kept = 0, clips = 0, clips_kept = 0;
    void add(const std::vector<PatternHit>& exhaustive, const std::vector<PatternHit>& gated) {
        hits += static_cast<std::int64_t>(exhaustive.size());
        for (const PatternHit& h : exhaustive)
            hits_kept += std::any_of(gated.begin(), gated.end(), [&](const PatternHit& g) { return g.fire == h.fire; });
        clips += !exhaustive.empty();
        clips_kept += !exhaustive.empty() && !gated.empty();
    }
    GateLoss& operator+=(const GateLoss& o) {
        hits += o.hits, hits_kept += o.hits_kept, clips += o.clips, clips_kept += o.clips_kept;
        return *this;
    }
    double hit_loss() const { return hits ? 1.0 - static_cast<double>(hits_kept) / static_cast<double>(hits) : 0; }
    double clip_loss() const { return clips ? 1.0 - static_cast<double>(clips_kept) / static_cast<double>(clips) : 0; }
    nlohmann::json json() const {
        return {{"exhaustive_hits", hits},   {"hits_kept", hits_kept},   {"hit_recall_loss", hit_loss()},
                {"exhaustive_clips", clips}, {"clips_kept", clips_kept}, {"clip_recall_loss", clip_loss()}};
    }
};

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

// What a class's template is learned over: a feature set, and one body region of it or
// every feature.
struct TemplateChoice {
    PatternFeatures features = PatternFeatures::relational31;
    std::optional<FeatureSet> region;
    // "31", "39", or with a region's initial: "31l", "39u".
    std::string name() const {
        return std::string(features == PatternFeatures::templates39 ? "39" : "31") +
               (region ? std::string(1, kSetNames[static_cast<int>(*region)][0]) : "");
    }
};

// Learns a pattern of class `cls` over `choice` from `train` (its other classes as negatives)
// and counts which clips of `test` it finds; given `on_train`, also which of `train` (how
// the pattern does on the performers it was learned from); given `loss`, what the keyframe
// gate loses on `test` against the exhaustive DTW.
Counts learn_and_search(const std::string& cls, const std::vector<const Clip*>& train,
                        const std::vector<const Clip*>& test, const TemplateChoice& choice, double& learn_s,
                        double& search_s, bool negatives = true, Counts* on_train = nullptr, GateLoss* loss = nullptr) {
    using clock = std::chrono::steady_clock;
    const int fs = static_cast<int>(choice.features);
    std::vector<std::vector<PatternCode>> ex, neg;
    for (const Clip* c : train) (c->cls == cls ? ex : neg).push_back(c->columns[fs]);
    if (!negatives) neg.clear();  // as a user with examples alone learns
    Counts counts;
    if (ex.empty()) return counts;
    auto t0 = clock::now();
    LearnOptions options;
    options.features = choice.features;
    options.region = choice.region;
    Pattern p = learn_pattern(cls, ex, neg, options);
    auto t1 = clock::now();
    double gated_s = 0;  // the gate's own search, not the evaluation's
    for (const Clip* c : test) {
        const std::vector<PatternHit> hits = search_pattern(*p.motion_template(), c->frames[fs], c->fps);
        counts.add(!hits.empty(), c->cls == cls);
        if (!loss) continue;
        const auto g0 = clock::now();
        loss->add(hits, search_pattern(*p.motion_template(), c->frames[fs], c->fps, TemplateGating::keyframes));
        gated_s += std::chrono::duration<double>(clock::now() - g0).count();
    }
    if (on_train)
        for (const Clip* c : train)
            on_train->add(!search_pattern(*p.motion_template(), c->frames[fs], c->fps).empty(), c->cls == cls);
    learn_s += std::chrono::duration<double>(t1 - t0).count();
    search_s += std::chrono::duration<double>(clock::now() - t1).count() - gated_s;
    return counts;
}

// A segment pattern of class `cls` learned from `train` (its other classes as negatives)
// in each index set; the set whose pattern finds the most training examples and the fewest
// negatives is kept (`set` its initial), and the clips of `test` it finds are counted. All
// clips at one rate.
Counts learn_and_search_segments(const std::string& cls, const std::vector<const Clip*>& train,
                                 const std::vector<const Clip*>& test, char& set, double& seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::vector<FrameCodes>> ex, neg;
    for (const Clip* c : train) (c->cls == cls ? ex : neg).push_back(c->codes);
    Counts counts;
    if (ex.empty() || test.empty()) return counts;
    SegmentPattern best;
    SegmentLearning best_found{-1, 0};
    for (int s = 0; s < kSetCount; ++s) {
        const auto fs = static_cast<FeatureSet>(s);
        SegmentLearning found;
        SegmentPattern p =
            learn_segment_pattern(ex, neg, train[0]->fps, fs, full_mask(fs), QueryMode::adaptive, 2, found);
        if (best_found.examples_found < 0 || found.beats(best_found))
            best = p, best_found = found, set = kSetNames[s][0];
    }
    std::vector<std::vector<FrameCodes>> test_codes;
    for (const Clip* c : test) test_codes.push_back(c->codes);
    const std::vector<bool> hit = clips_hit(best, test_codes, test[0]->fps);
    for (std::size_t i = 0; i < test.size(); ++i) counts.add(hit[i], test[i]->cls == cls);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return counts;
}

// The feature set and region for a class, chosen inside the training actors alone:
// leave-one-actor-out among them with each. Of every feature in the 31 or the 39, the
// higher F1 wins, a tie keeps the 31 (the paper's set, and half the per-frame cost live).
// A body region replaces it only when it gets at least two clips more right in those inner
// folds (a dozen examples a class: one clip is within their noise), the region with the
// higher F1 first.
TemplateChoice choose_template(const std::string& cls, const std::vector<const Clip*>& train, double& seconds) {
    std::set<std::string> actors;
    for (const Clip* c : train) actors.insert(c->actor);
    double unused = 0;
    auto inner = [&](const TemplateChoice& choice) {
        Counts total;
        for (const std::string& held : actors) {
            std::vector<const Clip*> inner_train, inner_test;
            for (const Clip* c : train) (c->actor == held ? inner_test : inner_train).push_back(c);
            total += learn_and_search(cls, inner_train, inner_test, choice, seconds, unused);
        }
        return total;
    };
    TemplateChoice best;  // the 31, every feature
    Counts best_counts = inner(best);
    if (const Counts c = inner({PatternFeatures::templates39, std::nullopt}); c.f1() > best_counts.f1())
        best = {PatternFeatures::templates39, std::nullopt}, best_counts = c;
    const int all_errors = best_counts.fp + best_counts.fn;
    double region_f1 = -1;
    for (const PatternFeatures features : {PatternFeatures::relational31, PatternFeatures::templates39})
        for (const FeatureSet region : {FeatureSet::lower, FeatureSet::upper})
            if (const Counts c = inner({features, region}); c.fp + c.fn + 2 <= all_errors && c.f1() > region_f1)
                best = {features, region}, region_f1 = c.f1();
    seconds += unused;
    return best;
}

// Every labelled clip's features, decimated columns and normalized poses.
// The clips of the labels files: HDM05's layout (one file, whole motions, paths relative
// to DIR) or sim's (one file per session). Each motion file is read once, its features
// computed over the whole file and cut to each of its clips.
std::vector<Clip> read_clips(const std::string& dir, const std::vector<std::string>& labels, LibraryTimes& times) {
    const bool sim = std::all_of(labels.begin(), labels.end(), is_sim_labels);
    if (!sim && labels.size() != 1)
        throw InputError(labels[1] + ": several labels files are sim's (action, start, end); this one is not");
    std::vector<Clip> clips = sim ? read_sim_labels(labels) : read_labels(dir, labels[0]);
    if (clips.empty()) throw InputError(labels[0] + ": no clips");
    std::vector<std::string> files;
    std::vector<std::vector<std::size_t>> clips_of;  // per file, its clips
    std::map<std::string, std::size_t> file_index;
    for (std::size_t i = 0; i < clips.size(); ++i) {
        const auto [it, fresh] = file_index.emplace(clips[i].path, files.size());
        if (fresh) files.push_back(clips[i].path), clips_of.emplace_back();
        clips_of[it->second].push_back(i);
    }
    for_each_motion(
        files, {},
        [&](std::size_t f, LoadedMotion& lm, std::vector<FrameCodes>& codes) {
            const int k = decimation_for(lm.poses.fps);
            const std::vector<TemplateCode> templates = compute_template_features(lm.poses, lm.units);
            for (std::size_t i : clips_of[f]) {
                Clip& c = clips[i];
                const int end = c.end < 0 ? lm.poses.frames : c.end;
                if (c.start < 0 || end > lm.poses.frames || c.start >= end)
                    throw InputError(
                        fmt::format("{}@{}:{}: the file has {} frames", c.path, c.start, end, lm.poses.frames));
                const auto first = static_cast<std::size_t>(c.start), count = static_cast<std::size_t>(end - c.start);
                c.codes.assign(codes.begin() + c.start, codes.begin() + end);
                c.frames[0] = relational_codes(c.codes);
                c.frames[1].assign(templates.begin() + c.start, templates.begin() + end);
                for (int s = 0; s < 2; ++s) c.columns[s] = decimate(c.frames[s], k);
                c.fps = lm.poses.fps;
                Poses range;
                range.fps = lm.poses.fps;
                range.frames = end - c.start;
                range.joints.assign(
                    lm.poses.joints.begin() + static_cast<std::ptrdiff_t>(first * kJointCount),
                    lm.poses.joints.begin() + static_cast<std::ptrdiff_t>((first + count) * kJointCount));
                c.poses = normalized_poses(range, lm.units.femur_l, k);
            }
        },
        times);
    return clips;
}

// One fold's motion templates, per class: on the held-out actor, and on the training
// actors they were learned from.
struct Fold {
    std::string held;
    std::map<std::string, Counts> held_out, on_train;
    GateLoss loss;  // the keyframe gate's, on the held-out actor
};

// What the evaluation counted, per class, over every fold.
struct EvalResults {
    std::map<std::string, Counts> mt, peer, segments;
    std::vector<Fold> per_fold;
    std::map<std::string, std::string> chosen;        // per class, the set of each fold: "39 31 39"
    std::map<std::string, std::string> segment_sets;  // per class, the index set of each fold: "l u l"
    std::size_t folds = 0, clips = 0, classes = 0;
    bool examples_only = false;
    double mt_learn_s = 0, mt_search_s = 0, peer_learn_s = 0, peer_search_s = 0, segments_s = 0, read_s = 0;
};

double mean_f1(const std::map<std::string, Counts>& m) {
    double s = 0;
    for (const auto& [c, k] : m) s += k.f1();
    return m.empty() ? 0 : s / static_cast<double>(m.size());
}

// The peer for one class and fold: the medoid example as template, its best threshold on
// the training set, then the held-out clips counted.
Counts peer_counts(const std::string& cls, const std::vector<const Clip*>& ex_clips,
                   const std::vector<const Clip*>& neg_clips, const std::vector<const Clip*>& test, double& learn_s,
                   double& search_s) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    std::size_t medoid = 0;
    float best = std::numeric_limits<float>::infinity();
    for (std::size_t a = 0; a < ex_clips.size(); ++a) {
        float total = 0;
        for (std::size_t b = 0; b < ex_clips.size(); ++b)
            if (a != b) total += pose_dtw(ex_clips[a]->poses, ex_clips[b]->poses);
        if (total < best) best = total, medoid = a;
    }
    const auto& tmpl = ex_clips[medoid]->poses;
    std::vector<float> pos_d, neg_d;
    for (std::size_t b = 0; b < ex_clips.size(); ++b)
        if (b != medoid) pos_d.push_back(pose_subsequence_distance(tmpl, ex_clips[b]->poses));
    for (const Clip* c : neg_clips) neg_d.push_back(pose_subsequence_distance(tmpl, c->poses));
    const float tau = choose_threshold(pos_d, neg_d);
    const auto t1 = clock::now();
    Counts counts;
    for (const Clip* c : test) counts.add(pose_subsequence_distance(tmpl, c->poses) <= tau, c->cls == cls);
    learn_s += std::chrono::duration<double>(t1 - t0).count();
    search_s += std::chrono::duration<double>(clock::now() - t1).count();
    return counts;
}

// Leave-one-actor-out: each actor held out in turn, every class learned from the others.
// features: one set for every class, or none to choose per class and fold.
EvalResults evaluate(const std::vector<Clip>& clips, std::optional<PatternFeatures> features, bool examples_only) {
    EvalResults r;
    std::set<std::string> actors, classes;
    for (const auto& c : clips) actors.insert(c.actor), classes.insert(c.cls);
    r.folds = actors.size(), r.clips = clips.size(), r.classes = classes.size();
    r.examples_only = examples_only;
    // Segment patterns are learned from clips at one rate (their segments are in frames).
    const bool one_rate = std::all_of(clips.begin(), clips.end(), [&](const Clip& c) { return c.fps == clips[0].fps; });
    auto append = [](std::string& list, const std::string& item) { list += (list.empty() ? "" : " ") + item; };
    Progress progress("folds", actors.size());
    std::size_t fold = 0;
    for (const std::string& held : actors) {
        progress.update(fold++);
        std::vector<const Clip*> train, test;
        for (const auto& c : clips) (c.actor == held ? test : train).push_back(&c);
        Fold& f = r.per_fold.emplace_back(Fold{held, {}, {}, {}});
        for (const std::string& cls : classes) {
            std::vector<const Clip*> ex_clips, neg_clips;
            for (const Clip* c : train) (c->cls == cls ? ex_clips : neg_clips).push_back(c);
            if (ex_clips.empty()) continue;
            const TemplateChoice choice =
                features ? TemplateChoice{*features, std::nullopt} : choose_template(cls, train, r.mt_learn_s);
            const Counts held_out = learn_and_search(cls, train, test, choice, r.mt_learn_s, r.mt_search_s,
                                                     !examples_only, &f.on_train[cls], &f.loss);
            r.mt[cls] += held_out;
            f.held_out[cls] = held_out;
            append(r.chosen[cls], choice.name());
            if (one_rate) {
                char segment_set = '-';
                r.segments[cls] += learn_and_search_segments(cls, train, test, segment_set, r.segments_s);
                append(r.segment_sets[cls], std::string(1, segment_set));
            }
            r.peer[cls] += peer_counts(cls, ex_clips, neg_clips, test, r.peer_learn_s, r.peer_search_s);
        }
    }
    return r;
}

std::string eval_json(EvalResults& r, std::optional<PatternFeatures> features) {
    nlohmann::json j;
    for (const auto& [c, k] : r.mt) {
        j["classes"][c] = k.json();
        j["classes"][c]["feature_sets"] = r.chosen[c];
        j["classes"][c]["dtw_f1"] = r.peer[c].f1();
    }
    for (const auto& [c, k] : r.segments) {
        j["segment_patterns"][c] = k.json();
        j["segment_patterns"][c]["sets"] = r.segment_sets[c];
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
    j["dtw_mean_f1"] = mean_f1(r.peer);
    // Whether the thresholds carry over to performers the pattern has not seen.
    for (const Fold& f : r.per_fold)
        j["generalization"].push_back({{"held_out_actor", f.held},
                                       {"train_mean_f1", mean_f1(f.on_train)},
                                       {"held_out_mean_f1", mean_f1(f.held_out)},
                                       {"keyframes", f.loss.json()}});
    GateLoss all;
    for (const Fold& f : r.per_fold) all += f.loss;
    j["keyframes"] = all.json();
    j["folds"] = r.folds;
    j["features"] = features ? std::string(feature_set_name(*features)) : "chosen per class on the training actors";
    j["examples_only"] = r.examples_only;
    j["rate_hz"] = kTemplateRate;
    j["gray_delta"] = LearnOptions{}.gray_delta;
    j["seconds"] = {{"kinedex_learn", r.mt_learn_s}, {"kinedex_search", r.mt_search_s},  {"dtw_learn", r.peer_learn_s},
                    {"dtw_search", r.peer_search_s}, {"segment_patterns", r.segments_s}, {"read_features", r.read_s}};
    return j.dump() + "\n";
}

std::string eval_text(EvalResults& r, std::optional<PatternFeatures> features) {
    std::string out = fmt::format(
        "leave-one-actor-out over {} actors, {} clips, {} classes, 30 Hz; features: {}\n", r.folds, r.clips, r.classes,
        features ? std::string(feature_set_name(*features)) + (r.examples_only ? ", learned from examples alone" : "")
                 : "31 or 39 per class and fold, all of them or one body region's (l, u), chosen on the training "
                   "actors (sets: one per fold)");
    // Segment patterns (learned from the same examples, in the index set that suits the
    // training actors best) side by side.
    auto segment_f1 = [&](const std::string& c) {
        return r.segments.count(c) ? fmt::format("{:.3f} ({})", r.segments.at(c).f1(), r.segment_sets[c])
                                   : std::string("-");
    };
    out += fmt::format("  {:<30} {:>6} {:>6} {:>6}   {:>7}   {:<8}   {}\n", "class", "P", "R", "F1", "DTW F1", "sets",
                       "segment patterns F1 (sets)");
    for (const auto& [c, k] : r.mt)
        out += fmt::format("  {:<30} {:>6.3f} {:>6.3f} {:>6.3f}   {:>7.3f}   {:<8}   {}\n", c, k.precision(),
                           k.recall(), k.f1(), r.peer[c].f1(), r.chosen[c], segment_f1(c));
    out += fmt::format("  {:<30} {:>6} {:>6} {:>6.3f}   {:>7.3f}   {:<8}   {}\n", "mean", "", "", mean_f1(r.mt),
                       mean_f1(r.peer), "", r.segments.empty() ? "-" : fmt::format("{:.3f}", mean_f1(r.segments)));
    out += "per fold, the motion templates' mean F1 on the actors they were learned from and on the one held out:\n";
    GateLoss all;
    for (const Fold& f : r.per_fold) {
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
    for (const Fold& f : r.per_fold) out += fmt::format("  held out {:<10} {}\n", f.held, loss_line(f.loss));
    out += fmt::format("  {:<19} {}\n", "all folds", loss_line(all));
    out += fmt::format(
        "  time: kinedex learn {:.2f} s, search {:.2f} s; DTW peer learn {:.2f} s, search {:.2f} s; segment patterns "
        "{:.2f} s\n",
        r.mt_learn_s, r.mt_search_s, r.peer_learn_s, r.peer_search_s, r.segments_s);
    std::string sca;
    for (const Sca06Row& row : kSca06)
        if (r.mt.count(row.ours))
            sca += fmt::format(
                "  {:<30} {:>6.3f} {:>6.3f} {:>6.3f}   SCA'06 {} (tau {:.2f}): P {:.3f} R {:.3f} F1 {:.3f}\n", row.ours,
                r.mt[row.ours].precision(), r.mt[row.ours].recall(), r.mt[row.ours].f1(), row.theirs, row.tau,
                row.precision, row.recall, row.f1);
    if (!sca.empty())
        out +=
            "side by side with SCA'06 (their database, their best threshold per class, chosen on their test set):\n" +
            sca;
    return out;
}

int run_eval(const std::string& dir, std::vector<std::string> labels, bool json,
             std::optional<PatternFeatures> features, bool examples_only) {
    if (labels.empty() && std::filesystem::exists(dir + "/labels.tsv")) labels = {dir + "/labels.tsv"};
    if (labels.empty() && std::filesystem::is_directory(dir)) {
        // Sim sessions: every NAME.labels.tsv in DIR, in name order.
        for (const auto& e : std::filesystem::directory_iterator(dir))
            if (e.path().string().ends_with(".labels.tsv")) labels.push_back(e.path().string());
        std::sort(labels.begin(), labels.end());
    }
    if (labels.empty()) throw InputError(dir + ": no labels.tsv, and no sim labels files (*.labels.tsv)");
    LibraryTimes times;
    const std::vector<Clip> clips = read_clips(dir, labels, times);
    // Examples alone leave no other classes to choose a set with: learn's default then.
    if (examples_only && !features) features = default_template_features(false);
    EvalResults r = evaluate(clips, features, examples_only);
    r.read_s = times.read + times.features;
    print_all(json ? eval_json(r, features) : eval_text(r, features));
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
                    "Feature set of the patterns: relational31, templates39, or auto (per class, chosen on the "
                    "training actors)")
        ->check(CLI::IsMember({"auto", "relational31", "templates39"}));
    return {cmd, [dir, labels, json, features, examples_only] {
                return run_eval(*dir, *labels, *json, parse_pattern_features(*features), *examples_only);
            }};
}

}  // namespace kinedex::cli
