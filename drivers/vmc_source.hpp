// Frames from a VMC performer (SlimeVR Server, XR Animator, VSeeFace, Warudo, Virtual
// Motion Capture, ...): OSC over UDP, bound to loopback unless told otherwise. The stream's
// skeleton comes from the bones' local positions in the first complete frame, its rate
// from the sender's clock or the arrivals of the first half second (or is given).
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/net.hpp"
#include "kinedex/drivers/sender_lock.hpp"
#include "kinedex/drivers/source_watch.hpp"
#include "kinedex/drivers/vmc_decoder.hpp"
#include "kinedex/stream/source.hpp"

namespace kinedex::drivers {

inline constexpr int kVmcDefaultPort = 39539;

struct VmcOptions {
    std::string host = "127.0.0.1";  // 0.0.0.0: every interface (the LAN)
    int port = kVmcDefaultPort;      // 0: a free port (tests)
    double fps = 0;                  // 0: measured at the start
    double wait_s = 0;               // for the first frame; 0: until `stop`
    SenderAddress sender;            // only this sender's datagrams (port 0: any port); empty: the first heard
    // While waiting for the first frame, a line for the operator when packets come but no
    // frame within half a second (the bones missing, say); unset: nothing is said until the wait ends.
    std::function<void(const std::string&)> notice;
};
// "vmc:[ADDRESS:]PORT[?fps=F&wait=S&sender=ADDR]" after the scheme, i.e. "39539" or
// "0.0.0.0:39539?fps=60&sender=192.168.1.20".
VmcOptions parse_vmc_uri(const std::string& rest);

// The one-line warning for a listener on `host` that the network can reach (empty for
// loopback): what anyone there can then do. `what` names the listener ("vmc:0.0.0.0:39539").
std::string exposure_warning(const std::string& what, const std::string& host, int port, const SenderAddress& pinned);

class VmcSource final : public stream::Source, private VmcDecoder::Listener {
public:
    // Binds the port, then waits for the first complete frame (and measures the rate);
    // throws Error when the port is taken, no sender came within wait_s, the
    // stream lacks bones the joints need, or `stop` was requested.
    VmcSource(const VmcOptions& options, std::stop_token stop);
    // Binds only: the port is known (for a test's sender) before the waiting begins.
    explicit VmcSource(const VmcOptions& options);
    // The waiting of the first constructor, for one made with the second.
    void wait_for_sender(std::stop_token stop);
    int port() const { return socket_.port(); }
    // The warning for a listener the network can reach; empty on loopback.
    std::string warning() const;
    stream::StreamSetup setup() override { return setup_; }
    void run(stream::FramePort& out, std::stop_token stop) override;
    bool live() const override { return true; }
    std::vector<std::pair<std::string, std::int64_t>> counters() const override;

private:
    void frame(const VmcFrame& f) override;
    void build_skeleton(const VmcFrame& f);
    void convert(const VmcFrame& f, stream::SkeletonFrame& out) const;
    // Reads one datagram (or waits timeout_ms) and decodes it.
    void receive(int timeout_ms);
    void report_news();
    void report_sender();
    double seconds() const;

    VmcOptions options_;
    UdpReceiver socket_;
    VmcDecoder decoder_{*this};
    HumanoidSkeleton humanoid_;
    stream::StreamSetup setup_;
    bool have_skeleton_ = false;
    std::optional<FrameClock> clock_;
    // Frames of the start, before the rate is known, delivered when the run begins.
    struct Early {
        stream::SkeletonFrame frame;
        std::int64_t arrival_ns;
        double sender_time;
    };
    std::vector<Early> early_;
    stream::FramePort* out_ = nullptr;
    stream::SkeletonFrame scratch_;
    std::vector<std::uint8_t> buffer_;
    SourceWatch watch_;
    SenderLock lock_;
    std::int64_t opened_ns_ = 0, arrival_ns_ = 0;
    std::int64_t dropped_by_pipeline_ = 0, oversized_ = 0;
    std::size_t last_error_offset_ = 0;
};

}  // namespace kinedex::drivers
