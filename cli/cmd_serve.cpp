// kinedex serve [--index DB.kdx] [--patterns P.json...] [--device URI | --replay FILE [--speed F|max]] [--port 8080]
//               [--bind 127.0.0.1] [--loop] [--start-on-connect] [--web DIR] [--record-limit SECONDS]
// An HTTP server for the web pages in cli/web/: the live view of a device's stream (and
// recording and learning a gesture into the running pipeline), and the library browser.
// Who may call it and its limits: cli/http_guard.hpp, cli/http_server.hpp, docs/web.md.
#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>

#include "cli/commands.hpp"
#include "cli/event_hub.hpp"
#include "cli/http_guard.hpp"
#include "cli/interrupt.hpp"
#include "cli/options.hpp"
#include "cli/serve_api.hpp"
#include "cli/serve_library.hpp"
#include "cli/serve_live.hpp"
#include "cli/sources.hpp"
#include "kinedex/core/offline/error.hpp"

// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include "cli/http_server.hpp"

namespace kinedex::cli {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct ServeArgs {
    std::string index, device, replay, speed = "1", bind = "127.0.0.1", web;
    double record_limit = kDefaultRecordSeconds;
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

bool is_loopback(const std::string& host) {
    return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

// The addresses a wildcard bind answers on: every interface's (IPv4, and IPv6 in brackets).
std::vector<std::string> interface_addresses() {
    std::vector<std::string> out;
    ifaddrs* list = nullptr;
    if (::getifaddrs(&list) != 0) return out;
    for (const ifaddrs* i = list; i; i = i->ifa_next) {
        if (!i->ifa_addr) continue;
        char text[INET6_ADDRSTRLEN] = {};
        if (i->ifa_addr->sa_family == AF_INET)
            ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr, text, sizeof text);
        else if (i->ifa_addr->sa_family == AF_INET6)
            ::inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6*>(i->ifa_addr)->sin6_addr, text, sizeof text);
        else
            continue;
        const std::string a = i->ifa_addr->sa_family == AF_INET6 ? "[" + std::string(text) + "]" : text;
        if (std::find(out.begin(), out.end(), a) == out.end()) out.push_back(a);
    }
    ::freeifaddrs(list);
    return out;
}

// The Host values the server answers to: the bound address (every interface's for a
// wildcard), and localhost beside a loopback one.
std::vector<std::string> answered_hosts(const std::string& bind, int port) {
    const std::string p = ":" + std::to_string(port);
    std::vector<std::string> hosts;
    if (bind == "0.0.0.0" || bind == "::" || bind.empty()) {
        hosts.push_back("127.0.0.1" + p);
        for (const std::string& a : interface_addresses()) hosts.push_back(a + p);
    } else {
        hosts.push_back((bind.find(':') != std::string::npos ? "[" + bind + "]" : bind) + p);
    }
    if (is_loopback(bind) || bind == "0.0.0.0" || bind == "::" || bind.empty()) hosts.push_back("localhost" + p);
    return hosts;
}

// One slot of kMaxEventStreams, given back when its response is done with.
struct EventStreamSlot {
    explicit EventStreamSlot(std::atomic<std::size_t>& n) : n_(n) {}
    ~EventStreamSlot() { --n_; }
    std::atomic<std::size_t>& n_;
};

int run_serve(const ServeArgs& a) {
    if (a.device.empty() && a.replay.empty() && a.index.empty())
        throw UsageError("serve needs --device URI (or --replay FILE), --index DB.kdx, or both");
    if (!a.device.empty() && !a.replay.empty()) throw UsageError("--device and --replay: one live stream at a time");
    const double speed = parse_speed(a.speed);
    const fs::path pages = web_dir(a.web);
    Interrupt interrupt;
    EventHub hub;
    std::optional<LiveSession> live;
    if (!a.device.empty() || !a.replay.empty()) {
        LiveConfig config{a.device, a.replay, speed, a.patterns, a.motion, a.loop};
        config.record_limit_s = a.record_limit;
        live.emplace(std::move(config), hub);
    }
    std::optional<LibraryService> library;
    if (!a.index.empty()) library.emplace(a.index, a.patterns, a.motion);

    GuardedServer server;
    const int port = server.bind_exclusive(a.bind, a.port);
    const HttpGuard guard(answered_hosts(a.bind, port), new_token());
    server.set_guard(&guard);
    const ServeApi api(guard, pages, live ? &*live : nullptr, library ? &*library : nullptr);

    std::once_flag started;
    std::atomic<std::size_t> streams{0};
    server.Get("/api/events", [&](const httplib::Request&, httplib::Response& res) {
        GuardedServer::answering();  // the head has passed the guard (the server's pre-routing)
        if (++streams > kMaxEventStreams) {
            --streams;
            GuardedServer::send(error_reply(503, "too many event streams open (" + std::to_string(kMaxEventStreams) +
                                                     "): close a page"),
                                res);
            return;
        }
        auto slot = std::make_shared<EventStreamSlot>(streams);
        auto seq = std::make_shared<std::uint64_t>(hub.head());
        auto hello = std::make_shared<bool>(true);
        res.set_header("Cache-Control", "no-cache");
        res.set_header("X-Content-Type-Options", "nosniff");
        res.set_chunked_content_provider(
            "text/event-stream", [&, slot, seq, hello](std::size_t, httplib::DataSink& sink) {
                // httplib calls this outside its routes' try: an
                // exception (out of memory) ends this stream only.
                try {
                    std::vector<std::string> messages;
                    if (*hello) {
                        *hello = false;
                        messages.push_back(sse_message("hello", api.state()));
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
                } catch (...) {
                    return false;
                }
            });
    });
    const auto answer = [&](const httplib::Request& req, httplib::Response& res) {
        GuardedServer::answering();
        GuardedServer::send(api.respond(GuardedServer::request_of(req)), res);
    };
    server.Get(".*", answer);
    server.Post(".*", answer);

    if (!is_loopback(a.bind))
        std::fprintf(stderr,
                     "kinedex serve: warning: listening on %s, not loopback only: anyone on the network can load the "
                     "pages, and anyone who sees the address with its token can record, learn and replace patterns\n",
                     a.bind.c_str());
    const std::string address = "http://" + guard.hosts().front() + "/";
    std::printf("kinedex serve: %s?token=%s (%s%s%s), Ctrl-C stops\n", address.c_str(), guard.token().c_str(),
                live ? "live.html" : "", live && library ? ", " : "", library ? "library.html" : "");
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
    cmd->add_option("--record-limit", a->record_limit,
                    "Longest recording from the page, in seconds of the stream (default 60): it stops growing there")
        ->check(CLI::Range(1.0, kMaxRecordSeconds));
    add_motion_options(*cmd, a->motion);
    return {cmd, [a] { return run_serve(*a); }};
}

}  // namespace kinedex::cli
