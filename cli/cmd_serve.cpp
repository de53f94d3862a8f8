// kinedex serve [--index DB.kdx] [--patterns P.json...] [--device URI | --replay FILE [--speed F|max]] [--port 8080]
//               [--bind 127.0.0.1] [--loop] [--start-on-connect] [--web DIR]
// An HTTP server for the web pages in cli/web/: the live view of a device's stream (and
// recording and learning a gesture into the running pipeline), and the library browser.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>

#include "cli/commands.hpp"
#include "cli/event_hub.hpp"
#include "cli/interrupt.hpp"
#include "cli/options.hpp"
#include "cli/serve_library.hpp"
#include "cli/serve_live.hpp"
#include "cli/sources.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/text.hpp"

// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace kinedex::cli {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct ServeArgs {
    std::string index, device, replay, speed = "1", bind = "127.0.0.1", web;
    std::vector<std::string> patterns;
    int port = 8080;
    bool loop = false, on_connect = false;
    MotionOptions motion;
};

// The pages: --web, else installed beside the command (share/kinedex/web), else the source tree's.
fs::path web_dir(const std::string& given) {
    if (!given.empty()) {
        if (!fs::is_directory(given)) throw UsageError("--web " + given + ": no such folder");
        return given;
    }
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec && fs::is_regular_file(exe.parent_path().parent_path() / "share/kinedex/web/index.html"))
        return exe.parent_path().parent_path() / "share/kinedex/web";
    return KINEDEX_WEB_DIR;
}

void reply_json(httplib::Response& res, const nlohmann::json& j) {
    res.set_content(j.dump(), "application/json");
}

// A handler whose errors come back as JSON: bad input 400 (its message), anything else 500.
template <class Body>
httplib::Server::Handler answer(Body body) {
    return [body](const httplib::Request& req, httplib::Response& res) {
        try {
            body(req, res);
        } catch (const InputError& e) {
            res.status = 400;
            reply_json(res, {{"error", e.what()}});
        } catch (const std::exception& e) {
            res.status = 500;
            reply_json(res, {{"error", e.what()}});
        }
    };
}

int param_int(const httplib::Request& req, const std::string& name, int fallback) {
    if (!req.has_param(name.c_str())) return fallback;
    const std::string text = req.get_param_value(name.c_str());
    double v = 0;
    if (!parse_number(text, v) || v != std::floor(v) || std::abs(v) > 1e9)
        throw InputError(name + " must be a whole number, got '" + text + "'");
    return static_cast<int>(v);
}

std::string param(const httplib::Request& req, const std::string& name, const std::string& fallback = "") {
    return req.has_param(name.c_str()) ? req.get_param_value(name.c_str()) : fallback;
}

int run_serve(const ServeArgs& a) {
    if (a.device.empty() && a.replay.empty() && a.index.empty())
        throw UsageError("serve needs --device URI (or --replay FILE), --index DB.kdx, or both");
    if (!a.device.empty() && !a.replay.empty()) throw UsageError("--device and --replay: one live stream at a time");
    const double speed = parse_speed(a.speed);
    const fs::path pages = web_dir(a.web);
    Interrupt interrupt;
    EventHub hub;
    std::optional<LiveSession> live;
    if (!a.device.empty() || !a.replay.empty())
        live.emplace(LiveConfig{a.device, a.replay, speed, a.patterns, a.motion, a.loop}, hub);
    std::optional<LibraryService> library;
    if (!a.index.empty()) library.emplace(a.index, a.patterns, a.motion);

    httplib::Server server;
    // A page holds one connection for its events; a few pages and their requests at once.
    server.new_task_queue = [] { return new httplib::ThreadPool(32); };
    if (!server.set_mount_point("/", pages.string())) throw InputError(pages.string() + ": cannot serve the pages");

    std::once_flag started;
    auto state = [&] {
        return nlohmann::json{{"live", live ? live->state() : nlohmann::json()},
                              {"library", library ? library->info() : nlohmann::json()}};
    };
    server.Get("/api/state",
               answer([&](const httplib::Request&, httplib::Response& res) { reply_json(res, state()); }));
    server.Get("/api/events", [&](const httplib::Request&, httplib::Response& res) {
        auto seq = std::make_shared<std::uint64_t>(hub.head());
        auto hello = std::make_shared<bool>(true);
        res.set_header("Cache-Control", "no-cache");
        res.set_chunked_content_provider("text/event-stream", [&, seq, hello](std::size_t, httplib::DataSink& sink) {
            std::vector<std::string> messages;
            if (*hello) {
                *hello = false;
                messages.push_back(sse_message("hello", state()));
                if (live && a.on_connect) std::call_once(started, [&] { live->start(interrupt.token()); });
            } else {
                messages = hub.next(*seq, 500ms);
                if (hub.closed()) {
                    sink.done();
                    return false;
                }
                if (messages.empty()) messages.push_back(": idle\n\n");  // finds a page that has gone
            }
            for (const std::string& m : messages)
                if (!sink.write(m.data(), m.size())) return false;
            return true;
        });
    });
    auto need_live = [&]() -> LiveSession& {
        if (!live) throw InputError("no live stream: start kinedex serve with --device URI");
        return *live;
    };
    auto need_library = [&]() -> LibraryService& {
        if (!library) throw InputError("no library: start kinedex serve with --index DB.kdx");
        return *library;
    };
    server.Post("/api/record/start", answer([&](const httplib::Request&, httplib::Response& res) {
                    need_live().record_start();
                    reply_json(res, {{"recording", true}});
                }));
    server.Post("/api/record/stop", answer([&](const httplib::Request& req, httplib::Response& res) {
                    reply_json(res, need_live().record_stop(param(req, "label")));
                }));
    server.Post("/api/learn", answer([&](const httplib::Request& req, httplib::Response& res) {
                    reply_json(res, need_live().learn(param(req, "label")));
                }));
    server.Get("/api/pattern", answer([&](const httplib::Request& req, httplib::Response& res) {
                   res.set_content(need_live().pattern_json(param(req, "name")), "application/json");
               }));
    server.Get("/api/query", answer([&](const httplib::Request& req, httplib::Response& res) {
                   reply_json(res, need_library().query({param(req, "clip"), param(req, "set", "all"),
                                                         param(req, "mode", "adaptive"), param(req, "features")}));
               }));
    server.Get("/api/search", answer([&](const httplib::Request& req, httplib::Response& res) {
                   std::vector<std::string> files;
                   for (std::size_t i = 0; i < req.get_param_value_count("pattern"); ++i)
                       files.push_back(req.get_param_value("pattern", i));
                   reply_json(res, need_library().search(files));
               }));
    server.Get("/api/poses", answer([&](const httplib::Request& req, httplib::Response& res) {
                   const int motion = param_int(req, "motion", -1);
                   if (motion < 0) throw InputError("poses needs motion=ID");
                   reply_json(res, need_library().poses(static_cast<std::size_t>(motion), param_int(req, "start", 0),
                                                        param_int(req, "end", -1), param_int(req, "step", 1)));
               }));

    const int port =
        a.port == 0 ? server.bind_to_any_port(a.bind) : (server.bind_to_port(a.bind, a.port) ? a.port : -1);
    if (port < 0) throw InputError("cannot listen on " + a.bind + ":" + std::to_string(a.port) + " (in use?)");
    std::printf("kinedex serve: http://%s:%d/ (%s%s%s), Ctrl-C stops\n", a.bind.c_str(), port, live ? "live.html" : "",
                live && library ? ", " : "", library ? "library.html" : "");
    std::fflush(stdout);
    std::stop_callback on_interrupt(interrupt.token(), [&] {
        hub.close();
        server.stop();
    });
    if (live && !a.on_connect) std::call_once(started, [&] { live->start(interrupt.token()); });
    server.listen_after_bind();
    hub.close();
    if (live) {
        live.reset();  // its threads stop and are joined
    }
    return 0;
}

}  // namespace

Command add_serve_command(CLI::App& app) {
    auto a = std::make_shared<ServeArgs>();
    CLI::App* cmd = app.add_subcommand("serve",
                                       "Web pages: the live stream, recording and learning gestures, and "
                                       "browsing a library's hits as moving skeletons");
    cmd->add_option("--index", a->index, "Index file for the library page");
    cmd->add_option("--patterns", a->patterns, "Pattern files: live from the start, and offered for search");
    cmd->add_option("--device", a->device, std::string("Live stream for the live page: ") + kDeviceUriHelp);
    cmd->add_option("--replay", a->replay, "Motion file for the live page, replayed through the pipeline");
    cmd->add_option("--speed", a->speed, "--replay's pacing: its rate times FACTOR (default 1), or max");
    cmd->add_option("--port", a->port, "TCP port (0: any free one; the address is printed)")
        ->check(CLI::Range(0, 65535));
    cmd->add_option("--bind", a->bind, "Address to listen on (default loopback only)");
    cmd->add_flag("--loop", a->loop, "Open the device again when its stream ends (a replayed file)");
    cmd->add_flag("--start-on-connect", a->on_connect,
                  "Open the device when the first page connects (a replayed file then plays from its start)");
    cmd->add_option("--web", a->web, "Folder of the pages (default: installed beside the command)");
    add_motion_options(*cmd, a->motion);
    return {cmd, [a] { return run_serve(*a); }};
}

}  // namespace kinedex::cli
