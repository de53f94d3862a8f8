// The receivers of a show's cues for tests run as scripts (tests/web/test_whole_show.py):
// a JACK server with the dummy driver (tests/jack_fixtures.hpp) and a JACK MIDI receiver
// on it, both libjack, not RtMidi; and a liblo OSC server on a free loopback port. Prints
// one JSON line on stdout when ready:
//   {"jack_server": NAME, "midi_in": "receiver:in", "osc_port": P, "rate": 48000, "period": 256}
// then obeys lines on stdin:
//   connect PORT  connect the output port whose name ends with ":PORT" (waits 10 s for it)
//                 to the receiver: {"connected": FULL_NAME} or {"connected": null}
//   dump          every message so far, one line each, then {"end": N}:
//                 {"midi": [B0, B1, B2], "frame": F, "ns": STEADY_NS}
//                 (F: the JACK frame it was stamped with; NS: the steady clock at the start
//                 of the cycle that delivered it, the clock of the OSC receipts)
//                 {"osc": ADDRESS, "args": [...], "ns": STEADY_NS}
//   quit          ends the JACK server and exits (so does the end of stdin)
#include <lo/lo.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/jack_fixtures.hpp"

namespace {

struct OscKept {
    std::mutex mutex;
    std::vector<nlohmann::json> messages;

    static int handler(const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* self) {
        auto* kept = static_cast<OscKept*>(self);
        const std::int64_t ns =
            std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
                .count();
        nlohmann::json args = nlohmann::json::array();
        // liblo's arguments lie at 4-byte offsets in the message and lo_arg is 8-aligned: read
        // them as bytes (a member access through a misaligned lo_arg* is undefined; UBSan).
        for (int i = 0; i < argc; ++i) {
            const auto* bytes = reinterpret_cast<const char*>(argv[i]);
            std::int32_t n = 0;
            float f = 0;
            switch (types[i]) {
                case 'i':
                    std::memcpy(&n, bytes, sizeof n);
                    args.push_back(n);
                    break;
                case 'f':
                    std::memcpy(&f, bytes, sizeof f);
                    args.push_back(f);
                    break;
                case 's':
                    args.push_back(std::string(bytes));
                    break;
                case 'T':
                    args.push_back(true);
                    break;
                case 'F':
                    args.push_back(false);
                    break;
                default:
                    args.push_back(nullptr);
            }
        }
        const std::lock_guard lock(kept->mutex);
        kept->messages.push_back({{"osc", path}, {"args", std::move(args)}, {"ns", ns}});
        return 0;
    }
};

void say(const nlohmann::json& j) {
    std::cout << j.dump() << "\n" << std::flush;
}

}  // namespace

int main() {
    using kinedex::test::JackMidiReceiver;
    using kinedex::test::JackServer;
    if (const auto why = JackServer::unavailable()) {
        say({{"unavailable", *why}});
        return 0;
    }
    JackServer server;
    JackMidiReceiver receiver(server.name(), "receiver");
    OscKept osc;
    lo_server_thread lo = lo_server_thread_new_with_proto(nullptr, LO_UDP, nullptr);
    if (!lo) {
        say({{"unavailable", "liblo cannot open a UDP port"}});
        return 1;
    }
    lo_server_thread_add_method(lo, nullptr, nullptr, &OscKept::handler, &osc);
    lo_server_thread_start(lo);
    say({{"jack_server", server.name()},
         {"midi_in", receiver.port_name()},
         {"osc_port", lo_server_thread_get_port(lo)},
         {"rate", receiver.rate()},
         {"period", JackServer::kPeriod}});
    for (std::string line; std::getline(std::cin, line);) {
        if (line.rfind("connect ", 0) == 0) {
            const std::string out = receiver.wait_for_output(line.substr(8), std::chrono::seconds(10));
            say({{"connected", !out.empty() && receiver.connect_from(out) ? nlohmann::json(out) : nlohmann::json()}});
        } else if (line == "dump") {
            std::size_t n = 0;
            for (const auto& m : receiver.messages()) {
                say({{"midi", std::vector<int>(m.bytes.begin(), m.bytes.begin() + m.size)}, {"frame", m.frame}, {"ns", m.seen_ns}});
                ++n;
            }
            const std::lock_guard lock(osc.mutex);
            for (const auto& m : osc.messages) say(m), ++n;
            say({{"end", n}});
        } else if (line == "quit") {
            break;
        }
    }
    lo_server_thread_stop(lo);
    lo_server_thread_free(lo);
    return 0;
}
