// Frames from Rokoko Studio's live stream (Livestream, Custom, JSON v3 over UDP), bound
// to loopback unless told otherwise. One actor of those in each datagram (?actor=NAME), or
// every actor heard while waiting, each a performer of its own (up to
// stream::kMaxPerformers; ?performers=N waits for N), which is said; an actor first heard
// once the stream runs is taken in too (on the first actor's skeleton). The stream's skeleton comes from the joints'
// positions in the first pose (Studio's actor is rigid), its rate from the datagrams' "fps" (or is given). Studio's
// world (Unity's axes, left-handed) is turned to a right-handed Y-up one once, here, by mirroring X; each joint's world
// rotation is taken relative to Studio's T-pose (kRokokoTPose), so that the skeleton's rest pose is the T-pose.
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
#include "kinedex/drivers/rokoko_decoder.hpp"
#include "kinedex/drivers/udp_sender_source.hpp"

namespace kinedex::drivers {

struct RokokoOptions {
    std::string host = "127.0.0.1";  // 0.0.0.0: every interface (the LAN)
    int port = kRokokoDefaultPort;   // 0: a free port (tests)
    std::string actor;               // the actor's name in Studio; empty: every one heard, the first heard first
    int performers = 0;              // without actor: wait for this many actors; 0: those heard
    double fps = 0;                  // 0: the datagrams' "fps"
    double wait_s = 0;               // for the first pose; 0: until `stop`
    SenderAddress sender;            // only this sender's datagrams; empty: the first heard
    // While waiting: a line for the operator when datagrams come but no pose within half a
    // second, and which actor is followed when none was asked for.
    std::function<void(const std::string&)> notice;
};
// "rokoko:[ADDRESS:]PORT[?actor=NAME&performers=N&fps=F&wait=S&sender=ADDR]" after the scheme.
RokokoOptions parse_rokoko_uri(const std::string& rest);

class RokokoSource final : public UdpSenderSource, private RokokoDecoder::Listener {
public:
    // Binds, then waits for the first poses; throws Error (the port taken, no pose within
    // wait_s, a stop).
    RokokoSource(const RokokoOptions& options, std::stop_token stop);
    // Binds only (a test's sender learns the port first).
    explicit RokokoSource(const RokokoOptions& options);
    void wait_for_sender(std::stop_token stop);
    std::string actor() const { return followed(); }
    std::vector<std::pair<std::string, std::int64_t>> counters() const override;

private:
    // Another actor of the leader's datagrams (UdpSenderSource::add_performer).
    RokokoSource(RokokoSource& leader, const char* actor);
    void pose(const RokokoPose& p) override;
    void other_actor(const char* name) override;
    // A follower for an actor first heard once running, with this source's skeleton.
    std::unique_ptr<UdpSenderSource> make_spare() override;
    // A spare follows `actor` from now on (source thread).
    void follow(const char* actor);
    // The actor this body is: the leader's decoder's, a follower's own name.
    const char* followed() const { return decoder_ ? decoder_->actor() : name_.data(); }
    std::string_view body_name() const override { return followed(); }
    void build_skeleton(const RokokoPose& p);
    void convert(const RokokoPose& p, stream::SkeletonFrame& out) const;
    Fault decode(std::span<const std::uint8_t> datagram) override;
    void restart_decoder() override {
        if (decoder_) decoder_->restart();
    }
    std::int64_t datagrams_decoded() const override { return decoder_ ? decoder_->counters().datagrams : 0; }
    void report_sender() override;
    void report_faults(std::int64_t now_ns) override;
    std::string wait_stopped() const override;
    std::string wait_timed_out() const override;
    std::string wait_notice() const override;
    double rate_of_early() const override;
    std::string heard() const;

    RokokoOptions options_;
    // The leader's: one parse of each datagram gives every body's pose (a follower's through
    // RokokoDecoder::also_follow); null in a follower, which keeps its actor's name.
    std::unique_ptr<RokokoDecoder> decoder_;
    std::array<char, RokokoPose::kMaxNameBytes + 1> name_{};
    RokokoSource* leader_source_ = nullptr;         // a follower's leader
    bool leader_ = true;                            // follows the others (a follower only takes poses)
    double first_fps_ = 0;                          // the first pose's "fps"
    std::array<int, kHumanoidBoneCount> parent_{};  // each bone's nearest ancestor present (-1: the hips')
    std::array<bool, kHumanoidBoneCount> adopted_{};
};

}  // namespace kinedex::drivers
