// Triggers as OSC messages over UDP (liblo). By default `/kinedex/trigger NAME FRAME TIME`;
// an address template per pattern (or for all) sends elsewhere, "{name}" standing for the
// pattern's name: "/cue/{name}/start" for QLab, "/live/clip/fire" for Ableton (with
// integer arguments given in the pattern's "osc" field), a TouchDesigner OSC In CHOP, ...
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kinedex/stream/pipeline.hpp"

namespace kinedex::stream {

struct OscRoute {
    std::string address = "/kinedex/trigger";  // may contain {name}
    std::vector<int> int_args;                 // when given, sent instead of NAME FRAME TIME
};

class OscSink final : public Sink {
public:
    // host:port; throws std::invalid_argument on a malformed target.
    OscSink(const std::string& host_port, OscRoute default_route, std::map<std::string, OscRoute> per_pattern = {});
    ~OscSink() override;
    void trigger(const Trigger& t, const Pattern& p, double latency_us) override;
    std::int64_t sent() const { return sent_; }
    std::int64_t failed() const { return failed_; }

private:
    struct Address;  // liblo's lo_address, freed with the sink
    std::unique_ptr<Address> address_;
    OscRoute default_;
    std::map<std::string, OscRoute> routes_;
    std::int64_t sent_ = 0, failed_ = 0;
};

}  // namespace kinedex::stream
