// kinedex index -o DB.kdx [--sets lower,upper,mixed] [--append] [--json] PATH...
// kinedex info DB.kdx [--json]
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "cli/progress.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/library_read.hpp"

namespace kinedex::cli {
namespace {

nlohmann::json summary(const Index& index) {
    nlohmann::json j;
    j["files"] = index.motions.size();
    j["frames"] = index.frames();
    const auto bytes = set_section_bytes(index);
    for (int s = 0; s < kSetCount; ++s) {
        const SetIndex& set = index.sets[s];
        if (!set.present) continue;
        j["sets"][std::string(kSetNames[s])] = {
            {"segments", set.segment_count()}, {"lists", set.nonempty_lists()}, {"bytes", bytes[s]}};
    }
    if (index.has_templates) {
        std::size_t runs = 0;
        for (const auto& r : index.templates) runs += r.size();
        j["templates39"] = {{"runs", runs}, {"bytes", template_section_bytes(index)}};
    }
    const auto runs_of = [](const std::vector<std::vector<TemplateRun>>& motions) {
        std::size_t runs = 0;
        for (const auto& r : motions) runs += r.size();
        return runs;
    };
    if (index.has_directions)
        j["directions12"] = {{"runs", runs_of(index.directions)}, {"bytes", direction_section_bytes(index)}};
    if (index.has_hands) j["hands8"] = {{"runs", runs_of(index.hands)}, {"bytes", hand_section_bytes(index)}};
    if (index.has_gait) j["gait3"] = {{"runs", runs_of(index.gait)}, {"bytes", gait_section_bytes(index)}};
    if (index.has_steps) j["steps1"] = {{"runs", runs_of(index.steps)}, {"bytes", step_section_bytes(index)}};
    if (index.has_swings) j["swings2"] = {{"runs", runs_of(index.swings)}, {"bytes", swing_section_bytes(index)}};
    return j;
}

std::string summary_text(const std::string& path, const nlohmann::json& j) {
    std::string out =
        fmt::format("{}: {} files, {} frames\n", path, j["files"].get<std::size_t>(), j["frames"].get<std::size_t>());
    for (auto& [name, s] : j["sets"].items()) {
        const double segs = s["segments"].get<double>();
        out += fmt::format(
            "  {:<6} {:>8} segments ({:.2f} % of frames), {:>5} lists, {:>9} bytes ({:.2f} bytes/segment)\n", name,
            s["segments"].get<std::size_t>(), 100 * segs / std::max(1.0, j["frames"].get<double>()),
            s["lists"].get<std::size_t>(), s["bytes"].get<std::size_t>(),
            s["bytes"].get<double>() / std::max(1.0, segs));
    }
    if (j.contains("templates39")) {
        const auto& t = j["templates39"];
        const double runs = t["runs"].get<double>();
        out += fmt::format(
            "  39-feature runs (for patterns in that set): {} ({:.2f} % of frames), {} bytes ({:.2f} "
            "bytes/run)\n",
            t["runs"].get<std::size_t>(), 100 * runs / std::max(1.0, j["frames"].get<double>()),
            t["bytes"].get<std::size_t>(), t["bytes"].get<double>() / std::max(1.0, runs));
    }
    const std::pair<const char*, const char*> more[] = {
        {"directions12", "direction-feature runs (directional51, gestures20, gait11, gait12, gestures22)"},
        {"hands8", "hand-feature runs (gestures20, gestures22)"},
        {"gait3", "gait-feature runs (gait11, gait12)"},
        {"steps1", "quick-step runs (gait12)"},
        {"swings2", "forearm-swing runs (gestures22)"}};
    for (const auto& [key, what] : more) {
        if (!j.contains(key)) continue;
        const auto& t = j[key];
        out += fmt::format("  {}: {} ({:.2f} % of frames), {} bytes\n", what, t["runs"].get<std::size_t>(),
                           100 * t["runs"].get<double>() / std::max(1.0, j["frames"].get<double>()),
                           t["bytes"].get<std::size_t>());
    }
    return out;
}

struct IndexArgs {
    std::string out;
    std::string sets = "lower,upper,mixed";
    std::vector<std::string> paths;
    bool append = false, json = false, keep_going = false, strict = false;
    MotionOptions motion;
};

int run_index(const IndexArgs& a) {
    using clock = std::chrono::steady_clock;
    std::array<bool, kSetCount> chosen{};
    std::stringstream ss(a.sets);
    for (std::string name; std::getline(ss, name, ',');) {
        auto s = parse_feature_set(name);
        if (!s) throw InputError("unknown feature set '" + name + "' (lower, upper, mixed)");
        chosen[static_cast<int>(*s)] = true;
    }
    auto files = expand_motion_paths(a.paths);
    if (files.empty()) throw InputError("no motion files (.bvh, .amc) under the given paths");
    LibraryReadOptions read;
    read.load = a.motion.load();
    read.keep_going = a.keep_going;
    LibraryRead library;
    {
        Progress progress("files", files.size());  // on a terminal; cleared once read
        read.progress = [&](std::size_t done, std::size_t) { progress.update(done); };
        library = read_library(files, read);
    }
    const LibraryTimes& times = library.times;
    const std::vector<SkippedFile>& skipped = library.skipped;
    std::vector<MotionFeatures>& motions = library.motions;
    if (motions.empty()) throw InputError(fmt::format("no file could be read ({} skipped)", skipped.size()));
    auto t0 = clock::now();
    Index index;
    if (a.append && std::filesystem::exists(a.out)) {
        index = read_index(a.out);
        append_to_index(index, motions);
    } else {
        index = build_index(motions, chosen);
    }
    write_index(a.out, index);
    const double index_s = std::chrono::duration<double>(clock::now() - t0).count();
    nlohmann::json j = summary(index);
    j["seconds"] = {{"read", times.read}, {"features", times.features}, {"index", index_s}};
    if (a.keep_going) {
        j["skipped"] = nlohmann::json::array();
        for (const SkippedFile& s : skipped) j["skipped"].push_back({{"file", s.path}, {"error", s.why}});
    }
    if (a.json) {
        print_all(j.dump() + "\n");
    } else {
        std::string text =
            summary_text(a.out, j) +
            fmt::format("  seconds: read {:.3f}, features {:.3f}, index {:.3f}\n", times.read, times.features, index_s);
        if (!skipped.empty()) text += fmt::format("  skipped {}:\n", count_of(skipped.size(), "file", "files"));
        for (const SkippedFile& s : skipped) text += "    " + s.why + "\n";
        print_all(text);
    }
    return a.strict && !skipped.empty() ? 1 : 0;
}

}  // namespace

Command add_index_command(CLI::App& app) {
    auto args = std::make_shared<IndexArgs>();
    CLI::App* cmd = app.add_subcommand("index", "Build an index of motion files (directories: recursively)");
    cmd->add_option("-o,--output", args->out, "Index file to write (atomically)")->required();
    cmd->add_option("--sets", args->sets, "Feature sets to index: comma-separated of lower, upper, mixed");
    cmd->add_flag("--append", args->append, "Add the motions to an existing index without recomputing it");
    cmd->add_flag("--json", args->json, "Print one JSON object (files, frames, sets, seconds)");
    cmd->add_flag("--keep-going", args->keep_going,
                  "Index the files that read well and list the others with their errors (exit 0)");
    cmd->add_flag("--strict", args->strict, "With --keep-going: exit 1 when a file was skipped")
        ->needs(cmd->get_option("--keep-going"));
    cmd->add_option("PATH", args->paths, "Motion files or directories")->required();
    add_motion_options(*cmd, args->motion);
    return {cmd, [args] { return run_index(*args); }};
}

Command add_info_command(CLI::App& app) {
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand("info", "Describe an index file");
    cmd->add_option("DB", *path, "Index file")->required();
    cmd->add_flag("--json", *json, "Print one JSON object (files, frames, sets)");
    return {cmd, [path, json] {
                Index index = read_index(*path);
                nlohmann::json j = summary(index);
                print_all(*json ? j.dump() + "\n" : summary_text(*path, j));
                return 0;
            }};
}

}  // namespace kinedex::cli
