// A simulated sensor suit that speaks the kinedex protocol through the Transport interface:
// it answers the handshake, then streams a motion's frames at their rate (or as fast as
// they are read), with faults injected on purpose.
#pragma once
#include <chrono>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "kinedex/core/runtime/skeleton.hpp"
#include "kinedex/firmware_host/protocol.hpp"
#include "kinedex/firmware_host/transport.hpp"

namespace kinedex::sim {

struct Faults {
    double drop = 0, duplicate = 0, reorder = 0, corrupt = 0;  // probabilities per frame message
    double jitter_ms = 0;                                      // extra delay of a frame, uniform in [0, jitter]
    double disconnect_at_s = -1;                               // the device goes away once, at this stream time
    double reconnect_after_s = 0.5;                            // ...and comes back this much later
    std::uint64_t seed = 1;
};

struct SimDeviceCounters {
    std::int64_t frames = 0, dropped = 0, duplicated = 0, reordered = 0, corrupted = 0, disconnects = 0;
};

class SimDevice final : public proto::Transport {
public:
    // speed: 1 real time, 0 as fast as the host reads.
    SimDevice(Motion motion, bool z_up, double speed, Faults faults);
    void open() override;
    void close() override;
    int read(std::uint8_t* buf, std::size_t capacity, int timeout_ms) override;
    bool write(const std::uint8_t* data, std::size_t size) override;
    std::string describe() const override { return "sim:" + motion_.path; }
    const SimDeviceCounters& counters() const { return counters_; }

private:
    using clock = std::chrono::steady_clock;
    void emit_frame(int index);
    Motion motion_;
    bool z_up_;
    double speed_;
    Faults faults_;
    std::mt19937_64 rng_;
    proto::Descriptor descriptor_;
    proto::StreamDecoder from_host_;
    std::deque<std::uint8_t> out_;
    std::vector<std::uint8_t> scratch_, held_;  // held_: a frame kept back to be reordered
    proto::DeviceFrame frame_;
    bool connected_ = false, streaming_ = false, finished_ = false, disconnected_once_ = false;
    int next_frame_ = 0;
    clock::time_point start_{}, away_until_{};
    SimDeviceCounters counters_;
};

}  // namespace kinedex::sim
