// kinedex serve's request handling without sockets (cli/serve_api.hpp), as the server calls
// it: a fuzzed method, path, query, headers and body, over a live session replaying a sim
// performer (so that recording, stopping and learning do their work). Every answer must be
// JSON (or a page), every refusal a JSON {"error": ...}, and nothing may throw.
//
// Input: a first byte of flags (bit 0: a right Host, 1: the token, 2: a JSON body's
// Content-Type and Content-Length, 3: a same-origin Origin), then lines: the method, the
// path, the query (k=v&k=v), headers (NAME: VALUE) up to an empty line, and the body.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/event_hub.hpp"
#include "cli/http_guard.hpp"
#include "cli/serve_api.hpp"
#include "cli/serve_live.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

using namespace kinedex;
namespace fs = std::filesystem;

const std::string kToken = "0123456789abcdef0123456789abcdef";
const std::string kHost = "127.0.0.1:8080";

struct World {
    World() {
        folder = fs::temp_directory_path() / ("kinedex_fuzz_http_" + std::to_string(::getpid()));
        fs::create_directories(folder / "web");
        std::ofstream(folder / "web" / "index.html") << "<p>kinedex</p>";
        const sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 20, 1));
        std::ofstream(folder / "show.bvh") << format_bvh(s.motion);
        cli::LiveConfig config;
        config.replay = (folder / "show.bvh").string();
        config.speed = 1;
        config.loop = true;
        config.record_limit_s = 2;
        live = std::make_unique<cli::LiveSession>(config, hub);
        live->start(stop.get_token());
        // The stream's set-up, so that a recording can start.
        for (int i = 0; i < 200 && live->state().at("fps") == 0.0; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        api = std::make_unique<cli::ServeApi>(guard, folder / "web", live.get(), nullptr);
    }
    ~World() {
        stop.request_stop();
        hub.close();
        live.reset();
        std::error_code ec;
        fs::remove_all(folder, ec);
    }
    fs::path folder;
    cli::EventHub hub;
    std::stop_source stop;
    cli::HttpGuard guard{{kHost}, kToken};
    std::unique_ptr<cli::LiveSession> live;
    std::unique_ptr<cli::ServeApi> api;
};

std::string_view next_line(std::string_view& rest) {
    const auto n = rest.find('\n');
    const std::string_view line = rest.substr(0, n);
    rest = n == std::string_view::npos ? std::string_view() : rest.substr(n + 1);
    return line;
}

cli::HttpRequest request_of(const std::uint8_t* data, std::size_t size) {
    cli::HttpRequest r;
    if (size == 0) return r;
    const std::uint8_t flags = data[0];
    std::string_view rest = fuzz::text_of(data + 1, size - 1);
    r.method = next_line(rest);
    r.path = next_line(rest);
    std::string_view query = next_line(rest);
    while (!query.empty()) {
        const auto amp = query.find('&');
        const std::string_view pair = query.substr(0, amp);
        const auto eq = pair.find('=');
        r.params.emplace(std::string(pair.substr(0, eq)),
                         eq == std::string_view::npos ? "" : std::string(pair.substr(eq + 1)));
        query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    }
    for (std::string_view line = next_line(rest); !line.empty(); line = next_line(rest)) {
        const auto colon = line.find(':');
        std::string name(line.substr(0, colon));
        for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        std::string_view value = colon == std::string_view::npos ? std::string_view() : line.substr(colon + 1);
        while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
        r.headers.emplace(std::move(name), std::string(value));
    }
    r.body = rest;
    if (flags & 1) r.headers.emplace("host", kHost);
    if (flags & 2) r.headers.emplace("x-kinedex-token", kToken);
    if (flags & 4) {
        r.headers.emplace("content-type", "application/json");
        r.headers.emplace("content-length", std::to_string(r.body.size()));
    }
    if (flags & 8) r.headers.emplace("origin", "http://" + kHost);
    return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static World world;
    const cli::HttpRequest req = request_of(data, size);
    const cli::HttpReply reply = world.api->respond(req);
    if (reply.status < 200 || reply.status > 599) fuzz::property_failed("an answer without an HTTP status");
    if (reply.content_type == "application/json") {
        const nlohmann::json j = nlohmann::json::parse(reply.body, nullptr, false);
        if (j.is_discarded()) fuzz::property_failed("an answer that is not JSON");
        if (reply.status >= 400 && !(j.is_object() && j.contains("error") && j["error"].is_string()))
            fuzz::property_failed("a refusal without {\"error\": ...}");
    } else if (reply.status != 200) {
        fuzz::property_failed("a refusal that is not JSON");
    }
    // The events a page would get must stay JSON too (finding 1: a label of %FF).
    static std::uint64_t seq = 0;
    for (const std::string& m : world.hub.next(seq, std::chrono::milliseconds(0))) {
        const auto data_at = m.find("\ndata: ");
        if (data_at == std::string::npos) fuzz::property_failed("an event without data");
        const auto end = m.find('\n', data_at + 7);
        if (nlohmann::json::parse(m.substr(data_at + 7, end - data_at - 7), nullptr, false).is_discarded())
            fuzz::property_failed("an event that is not JSON");
    }
    return 0;
}
