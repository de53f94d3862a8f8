// kinedex learn -o PATTERN.json --name NAME [--set ...] [--negative CLIP]... CLIP...
// kinedex search DB.kdx PATTERN.json... [--mirror] [--json]
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/library_json.hpp"
#include "cli/options.hpp"
#include "cli/progress.hpp"
#include "kinedex/core/offline/atomic_file.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/index_frames.hpp"
#include "kinedex/core/offline/labels.hpp"
#include "kinedex/core/offline/library_search.hpp"
#include "kinedex/core/offline/mirror.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/pattern_kind_choice.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/segment_pattern_learning.hpp"
#include "kinedex/core/offline/segment_pattern_search.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/core/runtime/mt_matcher.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/segment_pattern.hpp"
#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex::cli {
namespace {

struct LearnArgs {
    std::string out, name, set = "auto", features = "auto", kind = "template", mode = "adaptive", only;
    double slack = 2.0, refractory = 0;
    std::vector<std::string> clips, negatives;
    // Who performed each clip (empty: not known), beside clips and negatives once read.
    std::vector<std::string> clip_performers, negative_performers;
    std::string labels, label_class;
    MotionOptions motion;
    float gray_delta = LearnOptions{}.gray_delta;
    std::optional<float> threshold;  // the template's threshold as given, or
    float sensitivity = 1;           // the learned one times this
};

std::string segment_pattern_line(const LearnArgs& a, const Pattern& p,
                                 const std::vector<std::vector<FrameCodes>>& codes,
                                 const std::vector<std::vector<FrameCodes>>& negative_codes, double fps,
                                 int examples_found);

// A segment pattern: the segments in one set (spec §7) that the example clips share.
int run_learn_segments(const LearnArgs& a) {
    const std::array<FeatureCode, kSetCount> masks = query_masks(a.set == "auto" ? "all" : a.set, a.only);
    int set = -1;
    for (int s = 0; s < kSetCount; ++s)
        if (masks[s]) {
            if (set >= 0) {
                if (a.only.empty())
                    throw InputError("a segment pattern looks at one set: choose --set lower, upper or mixed");
                // Say which set each named feature is in.
                std::string sets;
                std::stringstream names(a.only);
                for (std::string name; std::getline(names, name, ',');)
                    sets += (sets.empty() ? "" : ", ") + name + " is in the " +
                            std::string(kSetNames[static_cast<int>(find_feature(name)->set)]) + " set";
                throw InputError("--only: a segment pattern looks at one set, and " + sets);
            }
            set = s;
        }
    if (set < 0) throw InputError("no features chosen for the pattern");
    // Every clip's features; the segments are in frames, so the clips share one rate.
    double fps = 0;
    Progress progress("clips", a.clips.size() + a.negatives.size());
    std::size_t read = 0;
    auto features_of = [&](const std::vector<std::string>& clips) {
        std::vector<std::vector<FrameCodes>> out;
        for (const auto& clip : clips) {
            progress.update(read++);
            const ClipFeatures c = clip_features(clip, a.motion.load());
            if (fps == 0) fps = c.motion.poses.fps;
            if (c.motion.poses.fps != fps)
                throw InputError(clip + ": " +
                                 fmt::format("{} frames a second, the first example {}: a segment "
                                             "pattern's clips share one rate",
                                             c.motion.poses.fps, fps));
            out.emplace_back(c.codes().begin(), c.codes().end());
        }
        return out;
    };
    const std::vector<std::vector<FrameCodes>> codes = features_of(a.clips), negative_codes = features_of(a.negatives);
    const QueryMode mode = *parse_query_mode(a.mode);  // the option checks the name
    SegmentLearning learning;
    SegmentPattern sp;
    try {
        sp = learn_segment_pattern(codes, negative_codes, fps, static_cast<FeatureSet>(set), masks[set], mode, a.slack,
                                   learning);
    } catch (const Error& e) {
        throw InputError(a.clips[0] + ": " + e.what());
    }
    sp.refractory_s = a.refractory;
    const Pattern p{a.name, sp, a.clips, false};
    write_file_atomic(a.out, pattern_to_json(p));
    print_all(segment_pattern_line(a, p, codes, negative_codes, fps, learning.examples_found) + "\n");
    return 0;
}

// What `learn` says of a segment pattern it wrote.
std::string segment_pattern_line(const LearnArgs& a, const Pattern& p,
                                 const std::vector<std::vector<FrameCodes>>& codes,
                                 const std::vector<std::vector<FrameCodes>>& negative_codes, double fps,
                                 int examples_found) {
    const SegmentPattern& sp = *p.segment_pattern();
    const int set = static_cast<int>(sp.set);
    std::string features;
    for (int b = 0; b < kSetSize[set]; ++b)
        if (sp.mask >> b & 1)
            features += std::string(features.empty() ? "" : ",") + std::string(feature_name(sp.set, b));
    const std::string bounds = sp.max_s > 0 ? fmt::format("fires {:.2f}-{:.2f} s after its start", sp.min_s, sp.max_s)
                                            : std::string("no duration bounds");
    std::string found = fmt::format("finds {} of {} examples", examples_found, codes.size());
    if (!negative_codes.empty())
        found += fmt::format(" and {} of {} negatives", std::ranges::count(clips_hit(sp, negative_codes, fps), true),
                             negative_codes.size());
    const auto fuzzy = std::ranges::count_if(sp.alternatives, [](const auto& more) { return !more.empty(); });
    const std::string elements = fuzzy > 0 ? fmt::format("{} elements, {} of them fuzzy,", sp.values.size(), fuzzy)
                                           : fmt::format("{} elements", sp.values.size());
    return fmt::format("{}: segment pattern '{}' ({} set, {}, {} over {}), {}; {}", a.out, p.name, kSetNames[set],
                       query_mode_name(sp.mode), elements, features, bounds, found);
}

// A clip argument that names a folder (no range).
bool is_folder(const std::string& clip) {
    return clip.find('@') == std::string::npos && std::filesystem::is_directory(clip);
}

// A folder among the clips stands for every motion file below it (whole files). Each
// clip's performer: `given` (the labels'), else with several folders among the clips the
// folder it came from (one folder per performer), else none.
void expand_folders(std::vector<std::string>& clips, std::vector<std::string>& performers) {
    performers.resize(clips.size());
    const auto folders = std::count_if(clips.begin(), clips.end(), is_folder);
    std::vector<std::string> out, who;
    for (std::size_t i = 0; i < clips.size(); ++i) {
        const std::string& c = clips[i];
        if (!is_folder(c)) {
            out.push_back(c), who.push_back(performers[i]);
            continue;
        }
        const std::vector<std::string> files = expand_motion_paths({c});
        if (files.empty()) throw InputError(c + ": no motion files (.bvh, .amc) in this folder");
        out.insert(out.end(), files.begin(), files.end());
        who.insert(who.end(), files.size(), folders > 1 ? c : std::string());
    }
    clips = out, performers = who;
}

bool is_below(const std::string& file, const std::vector<std::string>& folders) {
    const std::filesystem::path f = std::filesystem::weakly_canonical(file);
    for (const std::string& d : folders) {
        const std::filesystem::path folder = std::filesystem::weakly_canonical(d);
        const auto [end, _] = std::mismatch(folder.begin(), folder.end(), f.begin(), f.end());
        if (end == folder.end()) return true;
    }
    return false;
}

// --labels FILE --class NAME: the clips labelled NAME are examples, the others negatives;
// with folders among the clips, only the labelled clips below them. Without labels a folder
// is every motion file below it, as examples (or, after --negative, negatives).
LearnArgs with_labelled_clips(LearnArgs a) {
    if (a.labels.empty() != a.label_class.empty()) throw InputError("--labels and --class go together");
    if (!a.labels.empty()) {
        // Folders pick from the labelled clips; clips given stay examples as they are.
        std::vector<std::string> folders, clips;
        for (const std::string& c : a.clips) (is_folder(c) ? folders : clips).push_back(c);
        a.clips = clips;
        a.clip_performers.assign(a.clips.size(), "");
        a.negative_performers.assign(a.negatives.size(), "");
        std::size_t found = 0;
        for (const LabelledClip& c : read_labels(a.labels)) {
            if (!folders.empty() && !is_below(parse_clip(c.clip).file, folders)) continue;
            const bool example = c.label == a.label_class;
            (example ? a.clips : a.negatives).push_back(c.clip);
            (example ? a.clip_performers : a.negative_performers).push_back(c.performer);
            found += example;
        }
        if (found == 0)
            throw InputError(a.labels + ": no clip labelled '" + a.label_class + "'" +
                             (folders.empty() ? "" : " below the folders given"));
    }
    expand_folders(a.clips, a.clip_performers);
    expand_folders(a.negatives, a.negative_performers);
    if (a.clips.empty()) throw InputError("learn needs example clips (CLIP..., or --labels FILE --class NAME)");
    return a;
}

int run_learn(const LearnArgs& given) {
    const LearnArgs a = with_labelled_clips(given);
    if (a.kind == "segments") {
        if (a.threshold || a.sensitivity != 1)
            throw UsageError(
                "--threshold and --sensitivity are a motion template's: a segment pattern matches its "
                "segments exactly (--mode and --slack loosen it)");
        return run_learn_segments(a);
    }
    if (!a.only.empty()) throw UsageError("--only is a segment pattern's: give --kind segments");
    // A threshold given is a template's: the kind is not chosen then.
    const bool choose_kind = a.kind == "auto" && !a.threshold && a.sensitivity == 1;
    // Every clip's columns in every set learn may choose (or the one named), read once.
    const std::optional<PatternFeatures> named =
        a.features == "auto" ? std::nullopt : parse_pattern_features(a.features);
    const std::vector<PatternFeatures> sets = learning_sets(named);
    std::vector<ClipColumns> ex_columns, neg_columns;
    // Every frame's 31 features and its rate, for a segment pattern (when the kind is chosen).
    std::vector<std::vector<FrameCodes>> ex_codes, neg_codes;
    std::vector<double> ex_fps, neg_fps;
    double fps = 0;  // the first example's: the columns' duration is columns x decimation / rate
    Progress progress("clips", a.clips.size() + a.negatives.size());
    auto read = [&](const std::string& c, std::vector<ClipColumns>& columns,
                    std::vector<std::vector<FrameCodes>>& codes, std::vector<double>& rates) {
        progress.update(ex_columns.size() + neg_columns.size());
        const ClipFeatures clip = clip_features(c, a.motion.load());
        if (fps == 0) fps = clip.motion.poses.fps;
        columns.push_back(clip_columns(clip, sets));
        if (choose_kind) codes.emplace_back(clip.codes().begin(), clip.codes().end());
        rates.push_back(clip.motion.poses.fps);
    };
    for (const auto& c : a.clips) read(c, ex_columns, ex_codes, ex_fps);
    for (const auto& c : a.negatives) read(c, neg_columns, neg_codes, neg_fps);
    auto codes_at = [&](const std::vector<std::vector<FrameCodes>>& codes, std::size_t i) {
        return i < codes.size() ? std::span<const FrameCodes>(codes[i]) : std::span<const FrameCodes>();
    };
    std::vector<LearnClip> ex, neg;
    for (std::size_t i = 0; i < ex_columns.size(); ++i)
        ex.push_back({&ex_columns[i], a.clip_performers[i], codes_at(ex_codes, i), ex_fps[i]});
    for (std::size_t i = 0; i < neg_columns.size(); ++i)
        neg.push_back({&neg_columns[i], a.negative_performers[i], codes_at(neg_codes, i), neg_fps[i]});
    if (ex.size() == 1)
        std::fprintf(stderr,
                     "kinedex: warning: '%s' is learned from one example: its threshold has no spread of examples "
                     "to go by, and other performers may miss it (give several examples)\n",
                     a.name.c_str());
    Pattern p;
    KindChoice kind;
    LearnPatternJob job;
    job.name = a.name;
    job.examples = ex;
    job.negatives = neg;
    job.options.gray_delta = a.gray_delta;
    job.options.features = named;
    job.options.choose_region = a.set == "auto";
    if (a.set != "auto" && a.set != "all") job.options.region = *parse_feature_set(a.set);
    job.choose_kind = choose_kind;
    if (a.set != "auto" && a.set != "all") job.segment_sets = {*parse_feature_set(a.set)};
    job.slack = a.slack;
    job.pattern = &p;
    job.choice = &kind;
    job.Run();
    p.examples = a.clips;
    if (SegmentPattern* sp = p.segment_pattern()) {
        sp->refractory_s = a.refractory;
        write_file_atomic(a.out, pattern_to_json(p));
        SegmentLearning learning;
        learning.examples_found = static_cast<int>(std::ranges::count(clips_hit(*sp, ex_codes, fps), true));
        print_all(segment_pattern_line(a, p, ex_codes, neg_codes, fps, learning.examples_found) +
                  fmt::format("\nchosen: {}\n", kind.why));
        return 0;
    }
    const LearnChoice& choice = kind.template_choice;
    std::string threshold_note;
    if (MotionTemplate& t = *p.motion_template(); a.threshold) {
        threshold_note = fmt::format(" (--threshold; learned {:.3f})", t.threshold);
        t.threshold = *a.threshold;
    } else if (a.sensitivity != 1) {
        threshold_note = fmt::format(" (learned {:.3f} x --sensitivity {})", t.threshold, a.sensitivity);
        t.threshold = std::min(1.0f, t.threshold * a.sensitivity);
    } else if (choice.performers < 2 && neg.empty() && t.threshold != choose_threshold(t.example_distances, {})) {
        // The examples' spread alone would have set another: say why it is this one.
        const float kept = std::clamp(choose_threshold(t.example_distances, {}), kExamplesOnlyThresholds.lo,
                                      kExamplesOnlyThresholds.hi);
        threshold_note = t.threshold != kept ? std::string(" (examples alone: below the examples' mirror images)")
                                             : fmt::format(" (examples alone: kept within {:.2f}-{:.2f})",
                                                           kExamplesOnlyThresholds.lo, kExamplesOnlyThresholds.hi);
    }
    write_file_atomic(a.out, pattern_to_json(p));
    const MotionTemplate& t = *p.motion_template();
    std::string dist;
    for (float d : t.example_distances) dist += fmt::format(" {:.3f}", d);
    print_all(fmt::format(
        "{}: pattern '{}' ({} features), {} template columns ({:.2f} s), threshold {:.3f}{}; "
        "{} distances of the examples:{}\nchosen: {}\n",
        a.out, p.name, feature_count(t.features), t.columns(), t.columns() * decimation_for(fps) / fps, t.threshold,
        threshold_note, choice.performers < 2 ? "leave-one-out" : "leave-one-performer-out", dist, kind.why));
    return 0;
}

struct SearchArgs {
    std::string db;
    std::vector<std::string> patterns;
    bool json = false, mirror = false, keyframes = false;
    std::size_t limit = 20;
};

int run_search(const SearchArgs& a) {
    Index index = read_index(a.db);
    std::vector<Pattern> patterns;
    for (const auto& path : a.patterns) {
        patterns.push_back(pattern_from_json(path, read_file(path)));
        if (a.mirror) patterns.push_back(mirrored(patterns.back()));
    }
    const SearchAnswer answer =
        search_patterns(index, a.db, patterns, a.keyframes ? TemplateGating::keyframes : TemplateGating::exhaustive);
    const std::vector<LibraryHit>& found = answer.hits;
    const double micros = answer.micros;
    std::string out;
    if (a.json) {
        out = answer.json.dump() + "\n";
    } else {
        out = fmt::format(
            "{} in {:.1f} ms over {} (rank: 0 is a pattern's ideal, 1 its limit; score: a "
            "template's distance)\n",
            count_of(found.size(), "hit", "hits"), micros / 1000, count_of(index.motions.size(), "motion", "motions"));
        for (std::size_t i = 0; i < found.size() && i < a.limit; ++i) {
            const LibraryHit& f = found[i];
            const auto& m = index.motions[f.motion];
            const Pattern& p = patterns[f.pattern];
            const std::string score = p.motion_template() ? fmt::format("{:.3f}", f.score) : std::string("-");
            out += fmt::format("  {:.3f}  {:>5}  {:<14} {}@{}:{}  fire {}\n", f.rank, score,
                               p.name + (p.mirrored ? "@mirrored" : ""), m.path, f.start, f.end, f.fire);
        }
        if (found.size() > a.limit) out += fmt::format("  ... {} more (--limit)\n", found.size() - a.limit);
    }
    print_all(out);
    return 0;
}

}  // namespace

Command add_learn_command(CLI::App& app) {
    auto a = std::make_shared<LearnArgs>();
    CLI::App* cmd = app.add_subcommand(
        "learn", "Learn a pattern from example clips of one action: a motion template, or a segment pattern");
    cmd->add_option(
           "--kind", a->kind,
           "template (the default: a motion template from one or more examples), auto (a motion template, "
           "or a segment pattern where it does clearly better for each performer left out in turn, "
           "docs/patterns.md) or segments (the F-segments the examples share in one set, answered from the index and "
           "live on segment events)")
        ->check(CLI::IsMember({"auto", "template", "segments"}));
    cmd->add_option("--mode", a->mode, "Segment patterns: exact, fuzzy or adaptive (default)")
        ->check(CLI::IsMember({"exact", "fuzzy", "adaptive"}));
    cmd->add_option(
        "--only", a->only,
        "Segment patterns: look at only these features of one set (comma-separated names); overrides --set");
    cmd->add_option("--slack", a->slack,
                    "Segment patterns: a hit's start-to-fire time may be the example's divided or multiplied by this "
                    "(default 2; 0: no bounds)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--refractory", a->refractory,
                    "Segment patterns: seconds after a fire before the pattern fires again (default 0)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("-o,--output", a->out, "Pattern file to write (JSON)")->required();
    cmd->add_option("--name", a->name, "The pattern's name (the trigger's name live)")->required();
    cmd->add_option("--set", a->set,
                    "Features the pattern looks at: lower, upper, mixed, all, or auto (default: a template's region "
                    "chosen from its examples' performers, docs/patterns.md; a segment pattern needs one set)")
        ->check(CLI::IsMember({"lower", "upper", "mixed", "all", "auto"}));
    cmd->add_option("--features", a->features,
                    "Feature set: relational31 (the 2005 paper's), templates39 (spec section 6; better for kicks, "
                    "hops, elbow to knee), directional51 (the 39 and twelve that tell turning left from right, "
                    "travel direction, a hand over the head, waving), or auto (default: chosen from the examples' "
                    "performers when they have "
                    "several, docs/patterns.md; else relational31 with --negative, templates39 from examples alone)")
        ->check(CLI::IsMember(
            {"auto", "relational31", "templates39", "directional51", "gestures20", "gait11", "gait12", "gestures22"}));
    cmd->add_option(
           "--negative", a->negatives,
           "A clip of another action, one per flag (repeat it): a template's null-rejection threshold, a segment "
           "pattern's choice of features")
        ->allow_extra_args(false);
    cmd->add_option("--gray", a->gray_delta,
                    "Template entries within this of 0 or 1 are required, the rest do not care (default 0.05)")
        ->check(CLI::Range(0.0, 0.49));
    auto* threshold =
        cmd->add_option("--threshold", a->threshold,
                        "A template's threshold (MT distance at which it fires), instead of the learned one")
            ->check(CLI::Range(0.0001, 1.0));
    cmd->add_option("--sensitivity", a->sensitivity,
                    "The learned threshold times this: above 1 fires more readily (other performers, sloppier "
                    "moves), below 1 less (fewer false triggers)")
        ->check(CLI::Range(0.1, 10.0))
        ->excludes(threshold);
    cmd->add_option("CLIP", a->clips, "Example clips FILE or FILE@START:END");
    cmd->add_option("--labels", a->labels,
                    "A labels file (kinedex record --marks, kinedex sim, or HDM05's labels.tsv): with --class, its "
                    "clips of that class are examples and the others negatives; an actor column says who performed "
                    "each (otherwise several folders among the clips are one performer each)");
    cmd->add_option("--class", a->label_class, "The label of the examples in --labels");
    add_motion_options(*cmd, a->motion);
    return {cmd, [a] { return run_learn(*a); }};
}

Command add_search_command(CLI::App& app) {
    auto a = std::make_shared<SearchArgs>();
    CLI::App* cmd = app.add_subcommand("search", "Find every occurrence of learned patterns in an index");
    cmd->add_option("DB", a->db, "Index file")->required();
    cmd->add_option("PATTERN", a->patterns, "Pattern files (JSON)")->required();
    cmd->add_flag("--mirror", a->mirror, "Also search each pattern with left and right exchanged");
    cmd->add_flag("--keyframes", a->keyframes,
                  "Run each motion template's DTW only where its keyframe chain is alive, found from the index's "
                  "lists (docs/design.md: what it saves and loses); replay --keyframes fires the same");
    cmd->add_option("--limit", a->limit, "Hits to print without --json");
    cmd->add_flag("--json", a->json, "Print one JSON object (hits, stats)");
    return {cmd, [a] { return run_search(*a); }};
}

}  // namespace kinedex::cli
