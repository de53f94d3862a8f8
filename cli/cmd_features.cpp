// kinedex features FILE [--json] [--png OUT.png]
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/feature_png.hpp"
#include "cli/options.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/segmentation.hpp"

namespace kinedex::cli {
namespace {

struct FeaturesArgs {
    std::string clip;
    bool json = false;
    std::string png;
    std::string pattern_set;  // also print the clip's features in this pattern set
    MotionOptions motion;
};

int run_features(const FeaturesArgs& a) {
    const ClipFeatures clip = clip_features(a.clip, a.motion.load());
    const LoadedMotion& lm = clip.motion;
    std::span<const FrameCodes> feats = clip.codes();

    std::array<std::size_t, kSetCount> segments{};
    for (int s = 0; s < kSetCount; ++s) segments[s] = segment(feats, static_cast<FeatureSet>(s)).size();
    if (!a.png.empty()) write_feature_png(a.png, feats, lm.poses.fps, a.clip);

    std::string out;
    if (a.json) {
        nlohmann::json j;
        j["file"] = a.clip;
        j["frames"] = feats.size();
        j["fps"] = lm.poses.fps;
        auto& list = j["features"] = nlohmann::json::array();
        for (int s = 0; s < kSetCount; ++s)
            for (int b = 0; b < kSetSize[s]; ++b) {
                std::string values(feats.size(), '0');
                for (std::size_t f = 0; f < feats.size(); ++f)
                    if ((feats[f][s] >> b) & 1) values[f] = '1';
                list.push_back(
                    {{"name", feature_name(static_cast<FeatureSet>(s), b)}, {"set", kSetNames[s]}, {"values", values}});
            }
        for (int s = 0; s < kSetCount; ++s) j["segments"][std::string(kSetNames[s])] = segments[s];
        if (!a.pattern_set.empty()) {
            const PatternFeatures set = *parse_pattern_features(a.pattern_set);
            const std::vector<PatternCode> codes = template_columns(clip, set);
            auto& p = j["pattern_features"];
            p["set"] = a.pattern_set;
            auto& named = p["features"] = nlohmann::json::array();
            for (int b = 0; b < feature_count(set); ++b) {
                std::string values(codes.size(), '0');
                for (std::size_t f = 0; f < codes.size(); ++f)
                    if ((codes[f] >> b) & 1) values[f] = '1';
                named.push_back({{"name", pattern_feature_name(set, b)}, {"values", values}});
            }
        }
        out = j.dump() + "\n";
    } else {
        out += fmt::format("{}: {} frames at {:g} fps ({:.2f} s)\n", a.clip, feats.size(), lm.poses.fps,
                           feats.size() / lm.poses.fps);
        for (int s = 0; s < kSetCount; ++s)
            out += fmt::format("  {:<6} {:>5} segments ({:.1f} % of frames)\n", kSetNames[s], segments[s],
                               100.0 * segments[s] / std::max<std::size_t>(1, feats.size()));
        out += "  feature            on   runs\n";
        for (int s = 0; s < kSetCount; ++s)
            for (int b = 0; b < kSetSize[s]; ++b) {
                std::size_t on = 0, runs = 0;
                bool prev = false;
                for (const auto& f : feats) {
                    bool v = (f[s] >> b) & 1;
                    on += v;
                    runs += v && !prev;
                    prev = v;
                }
                out += fmt::format("  {:<17} {:>4.0f}% {:>5}\n", feature_name(static_cast<FeatureSet>(s), b),
                                   100.0 * on / std::max<std::size_t>(1, feats.size()), runs);
            }
        if (!a.png.empty()) out += fmt::format("  picture: {}\n", a.png);
    }
    print_all(out);
    return 0;
}

}  // namespace

Command add_features_command(CLI::App& app) {
    auto args = std::make_shared<FeaturesArgs>();
    CLI::App* cmd = app.add_subcommand("features", "Relational features and F-segments of a motion or clip");
    cmd->add_option("FILE", args->clip, "Motion file or clip FILE@START:END")->required();
    cmd->add_flag("--json", args->json, "Print one JSON object (contract: file, frames, fps, features, segments)");
    cmd->add_option("--png", args->png, "Draw the feature matrix to this PNG file");
    cmd->add_option("--pattern-features", args->pattern_set,
                    "With --json, also the clip's template columns (30 per second) in a pattern feature set (key "
                    "pattern_features)")
        ->check(CLI::IsMember(
            {"relational31", "templates39", "directional51", "gestures20", "gait11", "gait12", "gestures22"}));
    add_motion_options(*cmd, args->motion);
    return {cmd, [args] { return run_features(*args); }};
}

}  // namespace kinedex::cli
