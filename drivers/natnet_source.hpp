// Frames from OptiTrack Motive over NatNet, as the NatNet SDK's clients take them: a UDP
// command socket asks Motive's command port (1510) for its versions (NAT_CONNECT, answered
// with NAT_SERVERINFO) and its model descriptions (NAT_REQUEST_MODELDEF, NAT_MODELDEF); the
// frames come back to that socket (unicast, kept alive with NAT_KEEPALIVE every second) or
// to the data port (1511) of a multicast group (?multicast=ADDR). One skeleton of those in
// the stream: ?skeleton=NAME; without it every skeleton described, each a performer of
// its own (up to stream::kMaxPerformers; the others counted), which is said; a skeleton
// first seen in a frame once the stream runs (a performer walking into the volume, an asset
// enabled) has its description asked for again, as the SDK's clients do when a frame says
// the tracked models changed, and is taken in on the first skeleton's rest pose. Its bones,
// named by Motive's, FBX's or BVH's convention (with or without the asset's name as a
// prefix), map onto the humanoid bones; their offsets give the skeleton; each frame's bone
// rotations, local to their parents or global (Motive's "Local Rigid Bodies" setting, told
// apart on the first frame unless ?coordinates= says), become local rotations of the
// stream. Motive's Y-up right-handed world is the stream's (?up=z for a Motive set to Z
// up). Only the server's address is heard. A Motive silent for 2 s (quit, restarted) is
// asked to connect again every second, and its next frame starts a new run.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <string_view>
#include <vector>

#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/drivers/natnet_decoder.hpp"
#include "kinedex/drivers/net.hpp"
#include "kinedex/drivers/udp_sender_source.hpp"

namespace kinedex::drivers {

enum class NatNetCoordinates { detect, local, global };

struct NatNetOptions {
    std::string server = "127.0.0.1";
    int command_port = kNatNetCommandPort;
    std::string multicast;  // the group; empty: unicast
    int data_port = kNatNetDataPort;
    std::string skeleton;  // the asset's name; empty: the first described
    NatNetCoordinates coordinates = NatNetCoordinates::detect;
    bool z_up = false;  // Motive's "Up Axis" set to Z
    double fps = 0;     // 0: from Motive's time stamps over the first frames
    double wait_s = 0;  // for Motive's answer and the first frame; 0: until `stop`
    // While waiting: a line for the operator (the skeleton followed, the coordinates found,
    // packets that make no frame).
    std::function<void(const std::string&)> notice;
};
// "natnet:SERVER[:PORT][?multicast=ADDR&skeleton=NAME&coordinates=local|global&up=y|z&fps=F
// &wait=S&data_port=P]" after the scheme.
NatNetOptions parse_natnet_uri(const std::string& rest);

// The humanoid bone a NatNet bone name stands for (Motive's "LUArm", FBX's "LeftArm", BVH's
// "LeftShoulder"...; the asset's name and "_" before it read past), -1 for none. The
// convention is the one most of the skeleton's names are in.
std::vector<int> natnet_humanoid_bones(const NatNetSkeletonDescription& skeleton);

class NatNetSource final : public UdpSenderSource, private NatNetFrameDecoder::Listener {
public:
    // Binds, asks Motive for its versions and models, then waits for the first frames;
    // throws Error (no answer, no such skeleton, no frame within wait_s, a stop).
    NatNetSource(const NatNetOptions& options, std::stop_token stop);
    // Binds only (a test's server learns nothing first; connect() asks).
    explicit NatNetSource(const NatNetOptions& options);
    void connect(std::stop_token stop);
    const NatNetServerInfo& server() const { return info_; }
    const std::string& skeleton_name() const { return skeleton_.name; }
    bool local_coordinates() const { return local_; }
    std::vector<std::pair<std::string, std::int64_t>> counters() const override;

private:
    // Another skeleton of the leader's frames (UdpSenderSource::add_performer).
    NatNetSource(NatNetSource& leader, const NatNetSkeletonDescription& skeleton);
    std::string_view body_name() const override { return skeleton_.name; }
    void frame(const NatNetFrame& f) override;
    // A skeleton the frames carry that no performer follows: its description is asked for
    // (tick), unless it was refused (source thread, no allocation).
    void other_skeleton(std::int32_t id) override;
    void models_changed() override;
    // A follower for a skeleton first described once running, with room for any skeleton's
    // bones (opening thread, allocates).
    std::unique_ptr<UdpSenderSource> make_spare() override;
    // Motive's descriptions once the stream runs (or while waiting): each skeleton no
    // performer follows is taken in (a spare's, no allocation) or refused and counted.
    void take_model(std::span<const std::uint8_t> packet);
    void take_skeleton(const NatNetSkeletonView& s);
    // A spare follows `s` from now on, on the leader's rest pose: false when its bones name
    // no hips, loop, or do not fit the room made (no allocation).
    bool follow_late(const NatNetSkeletonView& s);
    bool followed(std::int32_t id) const;
    bool refused(std::int32_t id) const;
    void refuse(std::int32_t id);
    // Each bone's parent's index and an order with parents first, from skeleton_'s ids and
    // parents; bone_slot_ from humanoid_of_. false for a loop (no allocation within the
    // vectors' room).
    bool map_bones();
    void ask_server(std::stop_token stop);
    void follow(const NatNetModel& model);
    void build_skeleton();
    void detect_coordinates(const NatNetFrame& f);
    void convert(const NatNetFrame& f, stream::SkeletonFrame& out) const;
    Fault decode(std::span<const std::uint8_t> datagram) override;
    bool take_reply(std::span<const std::uint8_t> datagram, const SenderAddress& from) override;
    void restart_decoder() override {
        if (decoder_) decoder_->restart();
    }
    std::int64_t datagrams_decoded() const override { return decoder_ ? decoder_->counters().packets : 0; }
    void report_sender() override;
    void report_faults(std::int64_t now_ns) override;
    void tick(std::int64_t now_ns) override;
    std::string wait_stopped() const override;
    std::string wait_timed_out() const override;
    std::string wait_notice() const override;
    double rate_of_early() const override;
    std::string heard() const;
    std::string where() const override;  // "natnet:SERVER:PORT", Motive's command port
    void send_request(NatNetMessage id, std::span<const std::uint8_t> payload);

    NatNetOptions options_;
    SenderAddress server_address_;          // the command port's
    std::unique_ptr<UdpReceiver> command_;  // multicast: the requests' socket (unicast: socket_)
    NatNetServerInfo info_;
    NatNetSkeletonDescription skeleton_;
    int skeleton_count_ = 0;
    std::unique_ptr<NatNetFrameDecoder> decoder_;
    std::vector<int> humanoid_of_;                     // by the description's bone index
    std::vector<int> parent_slot_;                     // the parent's index, -1 for the root
    std::vector<int> order_;                           // parents before children
    std::array<int, kHumanoidBoneCount> bone_slot_{};  // the description's index of each humanoid bone, -1
    bool local_ = true;
    bool coordinates_known_ = false;
    std::int64_t last_keep_alive_ns_ = 0;
    std::int64_t last_decoded_ns_ = 0;  // the last packet from Motive
    std::int64_t last_connect_ns_ = 0;
    bool silent_ = false;  // Motive silent past kReconnectNs: its next frame starts a new run
    bool leader_ = true;   // reads Motive's descriptions and takes late skeletons in (a follower only decodes)
    // A frame carried a skeleton no performer follows, or said the models changed, since the
    // last descriptions came: they are asked for again (at most every kAskAgainMs).
    bool ask_models_ = false;
    std::int64_t asked_models_ns_ = 0;
    std::int64_t model_requests_ = 0;  // NAT_REQUEST_MODELDEF sent once the opening was done
    // The command socket's replies lost or malformed, counted as the frames' socket's are:
    // requests sent again with no well-formed answer to the one before (at the opening and
    // for late skeletons), and replies from Motive refused unread (cut by the buffer, or a
    // header that is not NatNet's). Its kernel drops are command_->kernel_dropped()
    // (multicast; unicast shares the frames' socket and its count).
    std::int64_t command_unanswered_ = 0;
    std::int64_t command_malformed_ = 0;
    bool awaiting_model_ = false;                        // a NAT_REQUEST_MODELDEF sent once running, not yet answered
    std::int64_t bad_models_ = 0;                        // descriptions malformed once the opening was done
    std::int64_t late_refused_ = 0;                      // late skeletons whose bones make no humanoid (or do not fit)
    std::unique_ptr<NatNetSkeletonView> model_scratch_;  // the leader's, for take_model
    std::vector<std::uint8_t> command_buffer_;           // multicast: the command socket's answers
    // Skeleton ids no performer follows and none will (past the most, not humanoid): not
    // asked about again.
    std::array<std::int32_t, NatNetLimits::kMaxSkeletons> refused_{};
    int refused_count_ = 0;
};

}  // namespace kinedex::drivers
