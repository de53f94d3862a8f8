// kinedex sim -o OUT.bvh [--actions LIST] [--seed N] [--seconds S]
#include <fmt/format.h>

#include <filesystem>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/atomic_file.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/sim/humanoid.hpp"

namespace kinedex::cli {
namespace {

struct SimArgs {
    std::string out;
    std::string actions;
    std::uint64_t seed = 1;
    double seconds = 0;
};

int run_sim(const SimArgs& a) {
    std::vector<sim::Action> actions;
    std::stringstream ss(a.actions);
    std::string name;
    while (std::getline(ss, name, ',')) {
        sim::Action act;
        if (!sim::parse_action(name, act)) {
            std::string known;
            for (int k = 0; k < sim::kActionCount; ++k)
                known += std::string(known.empty() ? "" : ", ") + sim::action_name(static_cast<sim::Action>(k));
            throw InputError("unknown action '" + name + "' (known: " + known + ")");
        }
        actions.push_back(act);
    }
    if (actions.empty())
        for (auto k : sim::all_actions())
            if (k != sim::Action::idle) actions.push_back(k);
    sim::SessionSpec spec;
    if (a.seconds > 0)
        spec = sim::spec_for_duration(actions, a.seconds, a.seed);
    else {
        spec.actions = actions;
        spec.seed = a.seed;
    }
    const std::string ext = lower(std::filesystem::path(a.out).extension().string());
    if (ext != ".bvh" && ext != ".amc") throw InputError(a.out + ": sim writes .bvh or .amc (with its .asf) files");
    sim::Session s = sim::make_session(spec);
    s.motion.path = a.out;
    if (ext == ".bvh") {
        write_file_atomic(a.out, format_bvh(s.motion));
    } else {
        const auto names = sim::asf_bone_names(s.motion.skeleton);
        write_file_atomic(std::filesystem::path(a.out).replace_extension(".asf").string(), format_asf(s.motion, names));
        write_file_atomic(a.out, format_amc(s.motion, names));
    }
    const std::string labels = std::filesystem::path(a.out).replace_extension(".labels.tsv").string();
    write_file_atomic(labels, sim::format_labels(s));
    print_all(fmt::format("{}: {} frames at {:g} fps, {} labelled actions (labels in {})\n", a.out, s.motion.frames,
                          s.motion.fps, s.labels.size(), labels));
    return 0;
}

}  // namespace

Command add_sim_command(CLI::App& app) {
    auto args = std::make_shared<SimArgs>();
    CLI::App* cmd = app.add_subcommand("sim", "Generate a synthetic session of labelled actions");
    cmd->add_option("-o,--output", args->out,
                    "Output motion file: .bvh, or .amc with its .asf beside it; labels go to OUT.labels.tsv")
        ->required();
    cmd->add_option("--actions", args->actions,
                    "Comma-separated actions (idle, walk, jog, jump, hop, squat, kick_left, kick_right, "
                    "punch, wave, clap, arms_raised, walk_turn_left, walk_turn_right); default all but the "
                    "turning walks");
    cmd->add_option("--seed", args->seed, "Seed: body size, speed, amplitude, timing and noise follow from it");
    cmd->add_option("--seconds", args->seconds, "Repeat the actions in shuffled order to fill this many seconds");
    return {cmd, [args] { return run_sim(*args); }};
}

}  // namespace kinedex::cli
