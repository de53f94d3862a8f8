#include "cli/show_control.hpp"

#include <lo/lo.h>

#include <cstdio>
#include <vector>

#include "cli/event_hub.hpp"
#include "cli/http_guard.hpp"
#include "cli/show_session.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/drivers/net.hpp"

namespace kinedex::cli {

namespace {

// A message's arguments, checked against what its address takes.
struct Parsed {
    std::string path, types;
    std::vector<std::string> strings;
};

Parsed parse(const void* data, std::size_t size) {
    int result = 0;
    lo_message m = lo_message_deserialise(const_cast<void*>(data), size, &result);
    if (!m) throw InputError("not an OSC message (liblo error " + std::to_string(result) + "; bundles are not read)");
    Parsed p;
    const char* path = lo_get_path(const_cast<void*>(data), static_cast<ssize_t>(size));
    p.path = path ? path : "";
    const char* types = lo_message_get_types(m);
    p.types = types ? types : "";
    lo_arg** argv = lo_message_get_argv(m);
    for (std::size_t i = 0; i < p.types.size(); ++i)
        // As bytes: liblo's arguments lie at 4-byte offsets and lo_arg is 8-aligned (a member
        // access through a misaligned lo_arg* is undefined; UBSan).
        p.strings.push_back(p.types[i] == 's' || p.types[i] == 'S' ? std::string(reinterpret_cast<const char*>(argv[i]))
                                                                   : std::string());
    lo_message_free(m);
    return p;
}

std::string one_name(const Parsed& p) {
    if (p.types != "s" && p.types != "S") throw InputError(p.path + " takes one string, the pattern's name");
    if (!is_clean_text(p.strings[0]) || p.strings[0].empty() || p.strings[0].size() > kMaxNameBytes)
        throw InputError(p.path + ": not a pattern's name");
    return p.strings[0];
}

void no_args(const Parsed& p) {
    if (!p.types.empty()) throw InputError(p.path + " takes no arguments");
}

}  // namespace

ShowControl::ShowControl(const std::string& host, int port, ShowSession& show, EventHub& hub)
    : socket_(std::make_unique<drivers::UdpReceiver>(host, port)), show_(show), hub_(hub) {}

ShowControl::~ShowControl() {
    thread_.request_stop();
    if (thread_.joinable()) thread_.join();
}

int ShowControl::port() const {
    return socket_->port();
}

void ShowControl::start(std::stop_token stop) {
    thread_ = std::jthread([this, stop](std::stop_token own) {
        std::stop_source both;
        const auto forward = [&] { both.request_stop(); };
        std::stop_callback from_caller(stop, forward), from_owner(own, forward);
        listen(both.get_token());
    });
}

std::string ShowControl::obey(const void* data, std::size_t size) {
    const Parsed p = parse(data, size);
    if (p.path == "/kinedex/arm" || p.path == "/kinedex/disarm") {
        no_args(p);
        show_.set_armed(p.path == "/kinedex/arm");
        return p.path == "/kinedex/arm" ? "armed" : "disarmed";
    }
    if (p.path == "/kinedex/pattern/on" || p.path == "/kinedex/pattern/off") {
        const std::string name = one_name(p);
        const bool on = p.path == "/kinedex/pattern/on";
        show_.set_pattern(name, {{"enabled", on}});
        return name + (on ? " on" : " off");
    }
    if (p.path == "/kinedex/record/start") {
        no_args(p);
        show_.live().record_start();
        return "recording";
    }
    if (p.path == "/kinedex/record/stop") {
        if (!p.types.empty() && p.types != "s" && p.types != "S")
            throw InputError(p.path + " takes nothing or one string, the take's label");
        const nlohmann::json took = show_.live().record_stop(p.types.empty() ? "" : p.strings[0]);
        return "kept " + took.value("take", std::string("the take"));
    }
    if (p.path == "/kinedex/fire") {
        const std::string name = one_name(p);
        show_.fire(name);
        return "fired " + name;
    }
    throw InputError("no control " + (is_clean_text(p.path) ? p.path : std::string("(unreadable address)")) +
                     " (docs/osc.md, \"Control in\")");
}

void ShowControl::listen(std::stop_token stop) {
    std::vector<std::uint8_t> buf(kMaxControlBytes);
    std::string sender;
    while (!stop.stop_requested()) {
        bool truncated = false;
        const int n = socket_->receive(buf.data(), buf.size(), 200, truncated, sender);
        if (n <= 0) continue;
        nlohmann::json event;
        try {
            if (truncated) throw InputError("a message longer than " + std::to_string(kMaxControlBytes) + " bytes");
            event = {{"done", obey(buf.data(), static_cast<std::size_t>(n))}};
        } catch (const std::exception& e) {
            std::fprintf(stderr, "kinedex show: control in: %s\n", e.what());
            event = {{"error", e.what()}};
        }
        hub_.publish("control", event);
    }
}

}  // namespace kinedex::cli
