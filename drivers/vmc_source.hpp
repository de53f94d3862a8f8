// Frames from a VMC performer (SlimeVR Server, XR Animator, VSeeFace, Warudo, Virtual
// Motion Capture, ...): OSC over UDP, bound to loopback unless told otherwise. The stream's
// skeleton comes from the bones' local positions in the first complete frame, its rate
// from the sender's clock or the arrivals of the first half second (or is given).
#pragma once
#include <cstdint>
#include <functional>
#include <stop_token>
#include <string>
#include <vector>

#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/drivers/net.hpp"
#include "kinedex/drivers/udp_sender_source.hpp"
#include "kinedex/drivers/vmc_decoder.hpp"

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

class VmcSource final : public UdpSenderSource, private VmcDecoder::Listener {
public:
    // Binds the port, then waits for the first complete frame (and measures the rate);
    // throws Error when the port is taken, no sender came within wait_s, the
    // stream lacks bones the joints need, or `stop` was requested.
    VmcSource(const VmcOptions& options, std::stop_token stop);
    // Binds only: the port is known (for a test's sender) before the waiting begins.
    explicit VmcSource(const VmcOptions& options);
    // The waiting of the first constructor, for one made with the second.
    void wait_for_sender(std::stop_token stop);
    std::vector<std::pair<std::string, std::int64_t>> counters() const override;

private:
    void frame(const VmcFrame& f) override;
    void build_skeleton(const VmcFrame& f);
    void convert(const VmcFrame& f, stream::SkeletonFrame& out) const;
    Fault decode(std::span<const std::uint8_t> datagram) override;
    void restart_decoder() override { decoder_.restart(); }
    std::int64_t datagrams_decoded() const override { return decoder_.counters().packets; }
    void report_sender() override;
    void report_faults(std::int64_t now_ns) override;
    std::string wait_stopped() const override;
    std::string wait_timed_out() const override;
    std::string wait_notice() const override;
    double rate_of_early() const override;
    std::string heard() const;
    std::string why() const;

    VmcOptions options_;
    VmcDecoder decoder_{*this};
};

}  // namespace kinedex::drivers
