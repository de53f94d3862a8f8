// kinedex replay FILE --patterns PATTERN.json... [--asf FILE] [--speed FACTOR|max]
//                [--osc HOST:PORT] [--osc-address TEMPLATE] [--json]
#include <csignal>
#include <cstdio>

#include "cli/commands.hpp"
#include "cli/interrupt.hpp"
#include "cli/live.hpp"
#include "cli/options.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/drivers/file_replay.hpp"

namespace kinedex::cli {
namespace {

struct ReplayArgs {
    std::string file, speed = "1";
    LiveArgs live;
    MotionOptions motion;
};

int run_replay(const ReplayArgs& a) {
    const double speed = parse_speed(a.speed);
    const LoadOptions lo = a.motion.load();
    drivers::FileReplaySource source(read_motion(a.file, lo), speed, lo.up);
    Interrupt interrupt;
    return run_live(source, a.live, interrupt.token(), a.speed == "max");
}

}  // namespace

Command add_replay_command(CLI::App& app) {
    auto a = std::make_shared<ReplayArgs>();
    CLI::App* cmd = app.add_subcommand("replay", "Replay a motion file through the live pipeline and fire triggers");
    cmd->add_option("FILE", a->file, "Motion file")->required();
    cmd->add_option("--speed", a->speed, "Pacing: the recording's rate times FACTOR (1 = real time), or max");
    add_live_options(*cmd, a->live);
    add_motion_options(*cmd, a->motion);
    return {cmd, [a] { return run_replay(*a); }};
}

}  // namespace kinedex::cli
