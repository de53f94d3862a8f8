// kinedex record --device URI -o OUT.bvh [--seconds S] [--marks]
// What a source delivers, written as BVH when it ends, on Ctrl-C or after S seconds (an
// atomic write: an interrupted recording is a valid shorter file). With --marks each Enter
// marks the start or the end of an example (a line's text at the start is its label); the
// marks go to OUT.labels.tsv (file, start, end, label) for `kinedex learn --labels`.
#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include "cli/commands.hpp"
#include "cli/interrupt.hpp"
#include "cli/live.hpp"
#include "cli/options.hpp"
#include "cli/sources.hpp"
#include "kinedex/core/offline/atomic_file.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/stream/recorder.hpp"

namespace kinedex::cli {
namespace {

struct RecordArgs {
    std::string device, out;
    double seconds = 0;
    bool marks = false;
    MotionOptions motion;
};

struct Mark {
    std::int64_t start = 0, end = -1;
    std::string label;
};

// A line from stdin if one is ready within timeout_ms; false at none (or at its end).
bool read_line(int timeout_ms, std::string& line, bool& closed) {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (closed || ::poll(&p, 1, timeout_ms) <= 0) return false;
    if (!std::getline(std::cin, line)) {
        closed = true;
        return false;
    }
    return true;
}

int run_record(const RecordArgs& a) {
    if (std::filesystem::path(a.out).extension() != ".bvh") throw InputError(a.out + ": record writes a .bvh file");
    Interrupt interrupt;
    std::fprintf(stderr, "kinedex: opening %s (Ctrl-C stops)\n", a.device.c_str());
    const std::unique_ptr<stream::Source> source = open_device(a.device, a.motion, interrupt.token());
    std::unique_ptr<stream::Recorder> recorder;
    try {
        recorder = std::make_unique<stream::Recorder>(source->setup());
    } catch (const Error& e) {
        throw InputError(e.what());
    }
    print_source_events(*source, false);
    const double fps = source->setup().fps;
    std::stop_source stop;
    std::exception_ptr failure;
    std::atomic<bool> ended = false;
    std::jthread runner([&] {
        try {
            source->run(*recorder, stop.get_token());
        } catch (...) {
            failure = std::current_exception();
        }
        ended = true;
    });
    if (a.marks) std::fprintf(stderr, "kinedex: Enter marks an example's start (type its label first) and end\n");
    std::vector<Mark> marks;
    bool stdin_closed = !a.marks;
    const bool terminal = ::isatty(STDERR_FILENO);
    auto last_progress = std::chrono::steady_clock::now();
    while (!ended && !interrupt.interrupted() && !(a.seconds > 0 && recorder->frames() >= a.seconds * fps)) {
        std::string line;
        if (read_line(50, line, stdin_closed)) {
            const std::int64_t now = recorder->frames();
            if (marks.empty() || marks.back().end >= 0) {
                marks.push_back({now, -1, line.empty() ? "example" : line});
                std::fprintf(stderr, "kinedex: '%s' starts at frame %lld\n", marks.back().label.c_str(),
                             static_cast<long long>(now));
            } else {
                marks.back().end = now;
                std::fprintf(stderr, "kinedex: '%s' ends at frame %lld\n", marks.back().label.c_str(),
                             static_cast<long long>(now));
            }
        } else if (stdin_closed) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        if (terminal && std::chrono::steady_clock::now() - last_progress > std::chrono::seconds(1)) {
            last_progress = std::chrono::steady_clock::now();
            std::fprintf(stderr, "\rrecording: %lld frames (%.1f s)", static_cast<long long>(recorder->frames()),
                         recorder->frames() / fps);
        }
    }
    stop.request_stop();
    runner.join();
    if (terminal) std::fprintf(stderr, "\n");
    if (failure) std::rethrow_exception(failure);
    const Motion m = recorder->motion(a.out);
    if (m.frames == 0) throw InputError(a.device + ": no frame was recorded");
    write_file_atomic(a.out, format_bvh(m));
    std::string note;
    if (a.marks) {
        if (!marks.empty() && marks.back().end < 0) marks.back().end = m.frames;
        const std::string labels = std::filesystem::path(a.out).replace_extension(".labels.tsv").string();
        std::string tsv = "file\tstart\tend\tlabel\n";
        const std::string name = std::filesystem::path(a.out).filename().string();
        for (const Mark& k : marks)
            if (k.end > k.start) tsv += fmt::format("{}\t{}\t{}\t{}\n", name, k.start, k.end, k.label);
        write_file_atomic(labels, tsv);
        note = fmt::format(", {} examples marked in {}", marks.size(), labels);
    }
    print_all(fmt::format("{}: {} frames at {:g} fps from {}{}\n", a.out, m.frames, fps, a.device, note));
    return 0;
}

}  // namespace

Command add_record_command(CLI::App& app) {
    auto a = std::make_shared<RecordArgs>();
    CLI::App* cmd = app.add_subcommand("record", "Record what a device delivers as a BVH file (and mark examples)");
    cmd->add_option("--device", a->device, kDeviceUriHelp)->required();
    cmd->add_option("-o,--output", a->out, "BVH file to write")->required();
    cmd->add_option("--seconds", a->seconds, "Stop after this many seconds of the stream")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--marks", a->marks,
                  "Each Enter marks the start (a typed line is the label) or the end of an example; the marks go to "
                  "OUT.labels.tsv for kinedex learn --labels");
    add_motion_options(*cmd, a->motion);
    return {cmd, [a] { return run_record(*a); }};
}

}  // namespace kinedex::cli
