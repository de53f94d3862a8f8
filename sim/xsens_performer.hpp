// Any motion file played as Xsens MVN's network streamer plays a character: the pose as
// quaternions (MXTP02): 23 segments in MVN's order, absolute positions (metres) and
// orientations in MVN's Z-up, X-forward, right-handed world, big-endian, one datagram a
// pose (or split, the last flagged), MVN's sample counter and time code (ms); faults
// injected on purpose (drops, reordering, truncation). The 24 standard joints come from
// the VMC performer's humanoid bones; L3, which no standard joint needs, lies halfway
// between L5 and T12. An encoder of its own, independent of drivers/xsens_decoder.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <stop_token>
#include <string>
#include <vector>

#include "kinedex/sim/network_send.hpp"
#include "kinedex/sim/vmc_performer.hpp"

namespace kinedex::sim {

inline constexpr int kMvnSegments = 23;

struct MvnFramePose {
    std::array<std::array<float, 3>, kMvnSegments> p{};  // metres, MVN's world
    std::array<std::array<float, 4>, kMvnSegments> q{};  // re, i, j, k
};

class XsensPerformer {
public:
    explicit XsensPerformer(const VmcPerformer& performer);
    int frames() const { return static_cast<int>(frames_.size()); }
    double fps() const { return fps_; }
    const MvnFramePose& frame(int i) const { return frames_[static_cast<std::size_t>(i)]; }

private:
    std::vector<MvnFramePose> frames_;
    double fps_;
};

// A pose as MXTP02 datagrams of at most `per_datagram` segments each (23: one datagram).
std::vector<std::vector<std::uint8_t>> mvn_pose_datagrams(const MvnFramePose& pose, std::uint32_t sample,
                                                          std::uint32_t time_ms, int character, int per_datagram);

// A frame is a pose; a datagram cut short loses its pose.
struct XsensSendOptions : NetworkSendOptions {
    int per_datagram = kMvnSegments;
    int character = 0;  // MVN's character id (several performers: the first's, the next ones counting up)
};
struct XsensSendCounters : NetworkSendCounters {
    std::int64_t datagrams = 0;
};

// Plays the performer to host:port over UDP until its end (or forever with loop) or a stop.
XsensSendCounters send_xsens(const XsensPerformer& performer, const std::string& host, int port,
                             const XsensSendOptions& options, std::stop_token stop);
// Several performers in one stream, as MVN streams several characters: each sample, every
// performer's pose (performer k as character options.character + k), at the first one's
// rate, until the longest ends; a dropped or held back sample is every performer's.
XsensSendCounters send_xsens(std::span<const XsensPerformer* const> performers, const std::string& host, int port,
                             const XsensSendOptions& options, std::stop_token stop);

}  // namespace kinedex::sim
