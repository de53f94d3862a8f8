// Frames from Axis Neuron / Axis Studio's BVH broadcast: a TCP client of the suit
// software's server (default port 7001), or a UDP receiver bound to loopback unless told
// otherwise; the skeleton from the BVH file the software exports. A TCP server that goes
// away is reconnected to, with back-off.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>

#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/drivers/axis_decoder.hpp"
#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/net.hpp"
#include "kinedex/drivers/sender_lock.hpp"
#include "kinedex/drivers/source_watch.hpp"
#include "kinedex/stream/source.hpp"

namespace kinedex::drivers {

inline constexpr int kAxisDefaultPort = 7001;

struct AxisOptions {
    bool udp = false;
    std::string host = "127.0.0.1";  // TCP: the server; UDP: the address bound
    int port = kAxisDefaultPort;
    Motion skeleton;    // read from the BVH file (its first frame fills what a layout lacks)
    double fps = 0;     // 0: the BVH file's
    double wait_s = 0;  // TCP: for the server to accept; 0: until `stop`
    UpAxis up = UpAxis::automatic;
    SenderAddress sender;  // UDP: only this sender's datagrams (port 0: any port); empty: the first heard
};
// After "axis:" or "axis+udp:": [HOST:]PORT?skeleton=FILE.bvh[&fps=F&wait=S] (UDP: &sender=ADDR).
AxisOptions parse_axis_uri(const std::string& rest, bool udp, const LoadOptions& load);

class AxisSource final : public stream::Source, private AxisDecoder::Listener {
public:
    // TCP: connects (retrying until wait_s or `stop`); UDP: binds. Throws Error.
    AxisSource(AxisOptions options, std::stop_token stop);
    int port() const { return udp_ ? udp_->port() : options_.port; }
    // UDP: the warning for a listener the network can reach; empty on loopback and for TCP
    // (a client of the suit software's server).
    std::string warning() const;
    stream::StreamSetup setup() override { return setup_; }
    void run(stream::FramePort& out, std::stop_token stop) override;
    bool live() const override { return true; }
    std::vector<std::pair<std::string, std::int64_t>> counters() const override;

private:
    void frame(const float* channels, std::int64_t sequence) override;
    bool connect(const std::stop_token& stop, double wait_s);
    void watch();
    // The decoder's last refusal for the malformed report ("; the last: ..."), or "".
    std::string last_fault() const;
    void receive_datagram();
    double seconds() const;

    AxisOptions options_;
    stream::StreamSetup setup_;
    std::optional<UdpReceiver> udp_;
    TcpConnection tcp_;
    std::unique_ptr<AxisDecoder> decoder_;
    FrameClock clock_;
    stream::FramePort* out_ = nullptr;
    stream::SkeletonFrame scratch_;
    std::vector<std::uint8_t> buffer_;
    SourceWatch watch_;
    SenderLock lock_;
    std::int64_t opened_ns_ = 0, arrival_ns_ = 0;
    std::int64_t dropped_by_pipeline_ = 0, disconnects_ = 0, reconnects_ = 0;
};

}  // namespace kinedex::drivers
