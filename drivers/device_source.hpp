// Frames from a device over any transport (HID, USB, simulated): handshake, decode,
// sequence checks, and surviving the device going away (retry with back-off, resume).
#pragma once
#include <memory>

#include "kinedex/firmware_host/protocol.hpp"
#include "kinedex/firmware_host/transport.hpp"
#include "kinedex/stream/pipeline.hpp"

namespace kinedex::drivers {

class DeviceSource final : public stream::Source {
public:
    // Opens the transport and performs the handshake; throws Error with a
    // clear message when the device is absent or answers wrongly.
    // live: drop frames when the pipeline is behind (a real device); false: wait (a
    // simulated device read as fast as possible, where nothing may be lost).
    explicit DeviceSource(std::unique_ptr<proto::Transport> transport, bool live = true);
    stream::StreamSetup setup() override { return setup_; }
    void run(stream::FramePort& out, std::stop_token stop) override;
    bool live() const override { return live_; }
    std::vector<std::pair<std::string, std::int64_t>> counters() const override;

private:
    // HELLO, then wait for the DESCRIPTOR; false on timeout or a bad descriptor.
    void handshake();  // throws Error saying why
    void reconnect(const std::stop_token& stop);

    std::unique_ptr<proto::Transport> transport_;
    bool live_;
    proto::Descriptor descriptor_;
    stream::StreamSetup setup_;
    proto::StreamDecoder decoder_;
    proto::SequenceTracker sequence_;
    proto::ClockMapper clock_;
    std::int64_t frames_ = 0, malformed_ = 0, jitter_max_us_ = 0, disconnects_ = 0, reconnects_ = 0,
                 dropped_by_pipeline_ = 0;
    std::uint32_t first_sequence_ = 0;
    bool have_first_ = false;
};

}  // namespace kinedex::drivers
