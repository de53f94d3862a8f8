// Options shared by the commands that read motion files.
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "core/motion_file.hpp"

namespace kinedex::cli {

struct MotionOptions {
    std::string asf;
    std::string up = "auto";
    LoadOptions load() const;
};
void add_motion_options(CLI::App& cmd, MotionOptions& o);

// Prints to stdout only when the whole output is ready, so a failure leaves no partial output.
void print_all(const std::string& text);

}  // namespace kinedex::cli
