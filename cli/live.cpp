#include "cli/live.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <stop_token>
#include <thread>

#include "cli/options.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/json_fields.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/stream/json_sink.hpp"
#include "kinedex/stream/osc_sink.hpp"

namespace kinedex::cli {

void add_live_options(CLI::App& cmd, LiveArgs& a) {
    cmd.add_option("--patterns", a.patterns, "Pattern files (JSON, from kinedex learn)")->required();
    cmd.add_option("--osc", a.osc, "Send each trigger as OSC over UDP to HOST:PORT");
    cmd.add_option("--osc-address", a.osc_address,
                   "OSC address, {name} standing for the pattern (default /kinedex/trigger NAME FRAME TIME); a "
                   "pattern file's \"osc\": {\"address\": ..., \"args\": [ints]} overrides it");
    cmd.add_flag("--json", a.json, "JSON lines: one per trigger, a summary last");
}

void print_source_events(stream::Source& source, bool json) {
    const std::string name = source.setup().name;
    source.on_event([json, name](const stream::SourceEvent& e) {
        // One write per line: stdio locks the stream per call, so the sink thread's lines
        // and these never interleave.
        const std::string line =
            json ? nlohmann::json{{"event", e.kind}, {"t", e.t}, {"source", name}, {"detail", e.detail}}.dump() + "\n"
                 : fmt::format("kinedex: {}: {} ({:.2f} s): {}\n", name, e.kind, e.t, e.detail);
        std::fputs(line.c_str(), json ? stdout : stderr);
        if (json) std::fflush(stdout);
    });
}

int run_live(stream::Source& source, const LiveArgs& a, std::stop_token stop, bool full_speed) {
    std::vector<Pattern> patterns;
    std::map<std::string, stream::OscRoute> routes;
    std::map<std::string, std::string> file_of;  // a pattern's name -> its file
    for (const auto& path : a.patterns) {
        const std::string text = read_file(path);
        patterns.push_back(pattern_from_json(path, text));
        const auto [seen, fresh] = file_of.emplace(patterns.back().name, path);
        if (!fresh)
            std::fprintf(stderr, "kinedex: warning: %s and %s both name a pattern '%s': their triggers look alike\n",
                         seen->second.c_str(), path.c_str(), patterns.back().name.c_str());
        const nlohmann::json j = parse_json_file(path, text);
        if (j.contains("osc")) {
            // {"osc": {"address": "/cue/{name}/start", "args": [1, 2]}}: checked like the
            // pattern's own fields.
            const JsonFields osc(path, j.at("osc"), "osc.");
            stream::OscRoute r;
            r.address = osc.text_or("address", a.osc_address);
            if (r.address.empty() || r.address[0] != '/') osc.fail("address", "must start with '/'");
            if (osc.has("args"))
                for (double v : osc.numbers("args", -2147483648.0, 2147483647.0)) {
                    if (v != std::floor(v)) osc.fail("args", "must hold whole numbers (OSC int32)");
                    r.int_args.push_back(static_cast<int>(v));
                }
            routes[patterns.back().name] = r;
        }
    }
    std::vector<stream::Sink*> sinks;
    stream::JsonLinesSink json(stdout);
    stream::TextSink text(stdout);
    sinks.push_back(a.json ? static_cast<stream::Sink*>(&json) : &text);
    std::unique_ptr<stream::OscSink> osc;
    if (!a.osc.empty()) {
        try {
            osc = std::make_unique<stream::OscSink>(a.osc, stream::OscRoute{a.osc_address, {}}, routes);
        } catch (const std::invalid_argument& e) {
            throw InputError(e.what());
        }
        sinks.push_back(osc.get());
    }
    stream::PipelineOptions options;
    options.sink_poll = !full_speed;
    stream::Pipeline pipeline(std::move(patterns), sinks, options);
    print_source_events(source, a.json);
    if (!a.json)
        std::printf("%s: %s, Ctrl-C stops\n", source.setup().name.c_str(),
                    count_of(pipeline.patterns().size(), "pattern", "patterns").c_str());
    std::fflush(stdout);
    pipeline.run(source, stop);
    return 0;
}

}  // namespace kinedex::cli
