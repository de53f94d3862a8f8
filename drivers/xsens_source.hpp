// Frames from Xsens MVN Analyze/Animate's network streamer: the pose as quaternions
// (MXTP02) over UDP, bound to loopback unless told otherwise. One character of those
// sharing the port (?actor=ID), or every character heard while waiting, each a performer
// of its own (up to stream::kMaxPerformers; ?performers=N waits for N), which is said; a
// character first heard once the stream runs is taken in too (on the first character's
// skeleton), up to the same limit. The stream's skeleton
// comes from the segments' positions in the first pose (MVN's segments are rigid, so a
// joint's place in its parent segment is fixed), its rate from MVN's time code over the
// first poses (or is given). MVN's Z-up world is turned to a right-handed Y-up one once,
// here; the 23 segments map onto the humanoid bones the 24 standard joints are read from.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <stop_token>
#include <string>
#include <vector>

#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/drivers/net.hpp"
#include "kinedex/drivers/udp_sender_source.hpp"
#include "kinedex/drivers/xsens_decoder.hpp"

namespace kinedex::drivers {

struct XsensOptions {
    std::string host = "127.0.0.1";  // 0.0.0.0: every interface (the LAN)
    int port = kMvnDefaultPort;      // 0: a free port (tests)
    int actor = -1;                  // MVN's character id; -1: every one heard, the first heard first
    int performers = 0;              // without actor: wait for this many characters; 0: those heard
    double fps = 0;                  // 0: from the time code of the first poses
    double wait_s = 0;               // for the first pose; 0: until `stop`
    SenderAddress sender;            // only this sender's datagrams; empty: the first heard
    // While waiting: a line for the operator when datagrams come but no pose within half a
    // second, and which character is followed when none was asked for.
    std::function<void(const std::string&)> notice;
};
// "xsens:[ADDRESS:]PORT[?actor=ID&performers=N&fps=F&wait=S&sender=ADDR]" after the scheme.
XsensOptions parse_xsens_uri(const std::string& rest);

// MVN's world (Z up, X forward) to the right-handed Y-up one the features read, on a
// position and on a quaternion's w, x, y, z: (x, y, z) becomes (y, z, x). A rotation of
// the axes (no mirror), so left stays left.
inline std::array<float, 3> mvn_to_y_up(const std::array<float, 3>& p) {
    return {p[1], p[2], p[0]};
}
inline std::array<float, 4> mvn_to_y_up(const std::array<float, 4>& q) {
    return {q[0], q[2], q[3], q[1]};
}

// The humanoid bone each MVN segment stands for (-1: none; L3 lies between L5 and T12).
extern const std::array<int, kMvnSegmentCount> kMvnHumanoidBone;

class XsensSource final : public UdpSenderSource, private XsensDecoder::Listener {
public:
    // Binds, then waits for the first poses; throws Error (the port taken, no
    // pose within wait_s, a stop).
    XsensSource(const XsensOptions& options, std::stop_token stop);
    // Binds only (a test's sender learns the port first).
    explicit XsensSource(const XsensOptions& options);
    void wait_for_sender(std::stop_token stop);
    int character() const { return decoder_.character(); }
    std::vector<std::pair<std::string, std::int64_t>> counters() const override;

private:
    // Another character of the leader's datagrams (UdpSenderSource::add_performer).
    XsensSource(XsensSource& leader, int character);
    void pose(const MvnPose& p) override;
    void other_character(int character) override;
    // A follower for a character first heard once running, with this source's skeleton.
    std::unique_ptr<UdpSenderSource> make_spare() override;
    // A spare follows `character` from now on (source thread, no allocation).
    void follow(int character);
    std::string_view body_name() const override;
    void build_skeleton(const MvnPose& p);
    void convert(const MvnPose& p, stream::SkeletonFrame& out) const;
    Fault decode(std::span<const std::uint8_t> datagram) override;
    void restart_decoder() override { decoder_.restart(); }
    std::int64_t datagrams_decoded() const override { return decoder_.counters().datagrams; }
    void report_sender() override;
    void report_faults(std::int64_t now_ns) override;
    std::string wait_stopped() const override;
    std::string wait_timed_out() const override;
    std::string wait_notice() const override;
    double rate_of_early() const override;
    std::string heard() const;

    XsensOptions options_;
    XsensDecoder decoder_;
    bool leader_ = true;                             // follows the others (a follower only decodes)
    std::array<float, 3> spine_carries_{};           // T12's place in L5's frame in the first pose (Y up)
    mutable std::array<char, 12> character_name_{};  // body_name's: the character id in decimal
};

}  // namespace kinedex::drivers
