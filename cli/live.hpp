// What `replay` and `stream` share: patterns, sinks (JSON lines, text, OSC), Ctrl-C.
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "stream/pipeline.hpp"

namespace kinedex::cli {

struct LiveArgs {
    std::vector<std::string> patterns;
    std::string osc, osc_address = "/kinedex/trigger";
    bool json = false;
};
void add_live_options(CLI::App& cmd, LiveArgs& a);

// Runs the source through a pipeline with the patterns and sinks until it ends or Ctrl-C.
// full_speed: an unpaced replay, whose sink thread sleeps between triggers so that both
// cores go to frames.
int run_live(stream::Source& source, const LiveArgs& a, bool full_speed = false);

}  // namespace kinedex::cli
