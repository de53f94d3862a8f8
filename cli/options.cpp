#include "cli/options.hpp"

#include <cstdio>

namespace kinedex::cli {

LoadOptions MotionOptions::load() const {
    LoadOptions l;
    l.asf = asf;
    l.up = up == "y" ? UpAxis::y : up == "z" ? UpAxis::z : UpAxis::automatic;
    return l;
}

void add_motion_options(CLI::App& cmd, MotionOptions& o) {
    cmd.add_option("--asf", o.asf, "ASF skeleton for .amc files (default: found by name in the AMC's folder)");
    cmd.add_option("--up", o.up, "Up axis of the rig: y, z or auto (detected from the pose)")
        ->check(CLI::IsMember({"y", "z", "auto"}));
}

void print_all(const std::string& text) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
}

}  // namespace kinedex::cli
