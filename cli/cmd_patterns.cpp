// kinedex learn -o PATTERN.json --name NAME [--set ...] [--negative CLIP]... CLIP...
// kinedex search DB.kdx PATTERN.json... [--mirror] [--json]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/index_file.hpp"
#include "core/index_frames.hpp"
#include "core/pattern.hpp"
#include "core/template_features.hpp"
#include "core/text.hpp"

namespace kinedex::cli {
namespace {

struct LearnArgs {
    std::string out, name, set = "all", features = "relational31";
    std::vector<std::string> clips, negatives;
    MotionOptions motion;
    float gray_delta = LearnOptions{}.gray_delta;
};

std::vector<PatternCode> clip_columns(const std::string& clip, const LoadOptions& o, PatternFeatures set) {
    ClipFeatures c = clip_features(clip, o);
    const int k = decimation_for(c.motion.poses.fps);
    if (set == PatternFeatures::relational31) return decimate(c.codes(), k);
    // The clip's frames of the whole motion's features: velocities and hysteresis carry in.
    const auto all = compute_template_features(c.motion.poses, c.motion.units);
    return decimate(
        std::span(all).subspan(static_cast<std::size_t>(c.start), static_cast<std::size_t>(c.end - c.start)), k);
}

// The features of a body region in a pattern's set, [first, end): the 31 are lower, upper,
// mixed one after another; the 39 are upper (F1-F14), lower (F15-F26), mixed (F27-F39).
std::pair<int, int> region_of(PatternFeatures features, FeatureSet region) {
    if (features == PatternFeatures::templates39) {
        constexpr std::pair<int, int> kRanges[kSetCount] = {{14, 26}, {0, 14}, {26, 39}};
        return kRanges[static_cast<int>(region)];
    }
    int first = 0;
    for (int k = 0; k < static_cast<int>(region); ++k) first += kSetSize[k];
    return {first, first + kSetSize[static_cast<int>(region)]};
}

int run_learn(const LearnArgs& a) {
    const PatternFeatures features = *parse_pattern_features(a.features);
    std::vector<std::vector<PatternCode>> ex, neg;
    for (const auto& c : a.clips) ex.push_back(clip_columns(c, a.motion.load(), features));
    for (const auto& c : a.negatives) neg.push_back(clip_columns(c, a.motion.load(), features));
    LearnOptions options;
    options.gray_delta = a.gray_delta;
    options.features = features;
    Pattern p = learn_pattern(a.name, ex, neg, options);
    p.examples = a.clips;
    if (a.set != "all") {
        // Features outside the chosen region do not care (0.5 quantizes to gray).
        const auto [first, end] = region_of(features, *parse_feature_set(a.set));
        for (auto& col : p.mt)
            for (int f = 0; f < feature_count(p.features); ++f)
                if (f < first || f >= end) col[f] = 0.5f;
        p = pattern_from_json(a.out, pattern_to_json(p));
    }
    write_file_atomic(a.out, pattern_to_json(p));
    std::string dist;
    for (float d : p.example_distances) dist += fmt::format(" {:.3f}", d);
    print_all(fmt::format(
        "{}: pattern '{}' ({} features), {} template columns ({:.2f} s), threshold {:.3f}; "
        "leave-one-out distances of the examples:{}\n",
        a.out, p.name, feature_count(p.features), p.columns(), p.columns() / kTemplateRate, p.threshold, dist));
    return 0;
}

struct SearchArgs {
    std::string db;
    std::vector<std::string> patterns;
    bool json = false, mirror = false;
    std::size_t limit = 20;
};

int run_search(const SearchArgs& a) {
    Index index = read_index(a.db);
    std::vector<Pattern> patterns;
    for (const auto& path : a.patterns) {
        patterns.push_back(pattern_from_json(path, read_file(path)));
        if (a.mirror) patterns.push_back(mirrored(patterns.back()));
    }
    struct Found {
        std::uint32_t motion;
        const Pattern* pattern;
        PatternHit hit;
    };
    std::vector<Found> found;
    auto t0 = std::chrono::steady_clock::now();
    bool uses[2] = {false, false};
    for (const Pattern& p : patterns) uses[static_cast<int>(p.features)] = true;
    for (std::uint32_t m = 0; m < index.motions.size(); ++m) {
        std::vector<PatternCode> codes[2];  // every frame's code per pattern feature set
        try {
            if (uses[0]) codes[0] = relational_codes(frames_of(index, m));
            if (uses[1]) codes[1] = template_frames_of(index, m);
        } catch (const std::invalid_argument& e) {
            throw InputError(a.db + ": " + e.what());
        }
        for (const Pattern& p : patterns)
            for (const PatternHit& h : search_pattern(p, codes[static_cast<int>(p.features)], index.motions[m].fps))
                found.push_back({m, &p, h});
    }
    const double micros = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    std::stable_sort(found.begin(), found.end(),
                     [](const Found& x, const Found& y) { return x.hit.score < y.hit.score; });
    std::string out;
    if (a.json) {
        nlohmann::json j;
        j["hits"] = nlohmann::json::array();
        for (const Found& f : found)
            j["hits"].push_back(hit_json(index.motions[f.motion], f.hit.start, f.hit.end, f.hit.fire,
                                         f.pattern->name + (f.pattern->mirrored ? "@mirrored" : ""), f.hit.score));
        j["stats"] = {{"micros", micros}, {"hits", found.size()}, {"motions", index.motions.size()}};
        out = j.dump() + "\n";
    } else {
        out = fmt::format("{} hits in {:.1f} ms over {} motions (score: MT distance, smaller is closer)\n",
                          found.size(), micros / 1000, index.motions.size());
        for (std::size_t i = 0; i < found.size() && i < a.limit; ++i) {
            const Found& f = found[i];
            const auto& m = index.motions[f.motion];
            out += fmt::format("  {:.3f}  {:<14} {}@{}:{}  fire {}\n", f.hit.score, f.pattern->name, m.path,
                               f.hit.start, f.hit.end, f.hit.fire);
        }
        if (found.size() > a.limit) out += fmt::format("  ... {} more (--limit)\n", found.size() - a.limit);
    }
    print_all(out);
    return 0;
}

}  // namespace

Command add_learn_command(CLI::App& app) {
    auto a = std::make_shared<LearnArgs>();
    CLI::App* cmd = app.add_subcommand("learn", "Learn a pattern (motion template) from example clips of one action");
    cmd->add_option("-o,--output", a->out, "Pattern file to write (JSON)")->required();
    cmd->add_option("--name", a->name, "The pattern's name (the trigger's name live)")->required();
    cmd->add_option("--set", a->set, "Features the pattern looks at: lower, upper, mixed or all")
        ->check(CLI::IsMember({"lower", "upper", "mixed", "all"}));
    cmd->add_option("--features", a->features,
                    "Feature set: relational31 (the 2005 paper's, default) or templates39 (spec section 6; better "
                    "for kicks, hops, elbow to knee)")
        ->check(CLI::IsMember({"relational31", "templates39"}));
    cmd->add_option("--negative", a->negatives, "Clips of other actions, for the null-rejection threshold");
    cmd->add_option("--gray", a->gray_delta,
                    "Template entries within this of 0 or 1 are required, the rest do not care (default 0.05)")
        ->check(CLI::Range(0.0, 0.49));
    cmd->add_option("CLIP", a->clips, "Example clips FILE or FILE@START:END")->required();
    add_motion_options(*cmd, a->motion);
    return {cmd, [a] { return run_learn(*a); }};
}

Command add_search_command(CLI::App& app) {
    auto a = std::make_shared<SearchArgs>();
    CLI::App* cmd = app.add_subcommand("search", "Find every occurrence of learned patterns in an index");
    cmd->add_option("DB", a->db, "Index file")->required();
    cmd->add_option("PATTERN", a->patterns, "Pattern files (JSON)")->required();
    cmd->add_flag("--mirror", a->mirror, "Also search each pattern with left and right exchanged");
    cmd->add_option("--limit", a->limit, "Hits to print without --json");
    cmd->add_flag("--json", a->json, "Print one JSON object (hits, stats)");
    return {cmd, [a] { return run_search(*a); }};
}

}  // namespace kinedex::cli
