#include "kinedex/sim/natnet_performer.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <random>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/sim/paced_frames.hpp"
#include "kinedex/sim/placed_pose.hpp"

namespace kinedex::sim {
namespace {

using B = HumanoidBone;

// The humanoid bone each Motive bone is sent from, by id - 1.
constexpr B kFromBone[kMotiveBones] = {B::hips,
                                       B::spine,
                                       B::chest,
                                       B::neck,
                                       B::head,
                                       B::left_shoulder,
                                       B::left_upper_arm,
                                       B::left_lower_arm,
                                       B::left_hand,
                                       B::right_shoulder,
                                       B::right_upper_arm,
                                       B::right_lower_arm,
                                       B::right_hand,
                                       B::left_upper_leg,
                                       B::left_lower_leg,
                                       B::left_foot,
                                       B::right_upper_leg,
                                       B::right_lower_leg,
                                       B::right_foot,
                                       B::left_toes,
                                       B::right_toes};

// NAT_* message ids, written out here rather than taken from the decoder.
constexpr std::uint16_t kConnect = 0, kServerInfo = 1, kRequest = 2, kResponse = 3, kRequestModelDef = 4, kModelDef = 5,
                        kFrameOfData = 7, kDisconnect = 9, kKeepAlive = 10, kUnrecognized = 100;
// A client that sent nothing (no keep-alive) this long is dropped, as Motive drops it.
constexpr auto kClientTimeout = std::chrono::seconds(5);

std::array<float, 3> floats(const Eigen::Vector3d& v) {
    return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}
std::array<float, 4> floats(const Eigen::Quaterniond& q) {
    return {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()), static_cast<float>(q.w())};
}

struct Writer {
    std::vector<std::uint8_t> out;
    void u16(std::uint16_t v) {
        out.push_back(static_cast<std::uint8_t>(v));
        out.push_back(static_cast<std::uint8_t>(v >> 8));
    }
    void i32(std::int32_t v) {
        const auto u = static_cast<std::uint32_t>(v);
        for (int s = 0; s < 32; s += 8) out.push_back(static_cast<std::uint8_t>(u >> s));
    }
    void u64(std::uint64_t v) {
        for (int s = 0; s < 64; s += 8) out.push_back(static_cast<std::uint8_t>(v >> s));
    }
    void f32(float f) {
        std::int32_t bits = 0;
        std::memcpy(&bits, &f, 4);
        i32(bits);
    }
    void f64(double d) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &d, 8);
        u64(bits);
    }
    void text(const std::string& s) {
        out.insert(out.end(), s.begin(), s.end());
        out.push_back(0);
    }
    // A 4-byte byte count to be filled in by end() (4.1+), or nothing.
    std::size_t begin(bool sized) {
        if (!sized) return 0;
        i32(0);
        return out.size();
    }
    void end(bool sized, std::size_t from) {
        if (!sized) return;
        const auto n = static_cast<std::uint32_t>(out.size() - from);
        for (int s = 0; s < 4; ++s) out[from - 4 + s] = static_cast<std::uint8_t>(n >> (8 * s));
    }
    // The header with the payload's size, once the payload is written.
    std::vector<std::uint8_t> packet(std::uint16_t id) {
        std::vector<std::uint8_t> p(4 + out.size());
        p[0] = static_cast<std::uint8_t>(id);
        p[1] = static_cast<std::uint8_t>(id >> 8);
        p[2] = static_cast<std::uint8_t>(out.size());
        p[3] = static_cast<std::uint8_t>(out.size() >> 8);
        std::copy(out.begin(), out.end(), p.begin() + 4);
        return p;
    }
};

bool sized(const NatNetStreamLayout& l) {
    return l.major > 4 || (l.major == 4 && l.minor >= 1);
}

std::string bone_name(const NatNetStreamLayout& l, const std::string& skeleton, int b) {
    return l.prefix_names ? skeleton + "_" + kMotiveBoneNames[b] : std::string(kMotiveBoneNames[b]);
}

void rigid_body_description(Writer& w, const NatNetStreamLayout& l, const std::string& name, int id, int parent,
                            const std::array<float, 3>& offset) {
    w.text(name);
    w.i32(id);
    w.i32(parent);
    for (float c : offset) w.f32(c);
    if (l.major >= 3) w.i32(0);  // markers (their offsets, labels and, from 4.0, names)
}

void rigid_body(Writer& w, std::int32_t id, const std::array<float, 3>& p, const std::array<float, 4>& q) {
    w.i32(id);
    for (float c : p) w.f32(c);
    for (float c : q) w.f32(c);
    w.f32(0.0005f);  // mean marker error
    w.u16(1);        // tracked
}

}  // namespace

const std::array<const char*, kMotiveBones> kMotiveBoneNames = {
    "Hip",   "Ab",    "Chest",  "Neck",  "Head",  "LShoulder", "LUArm", "LFArm", "LHand", "RShoulder", "RUArm",
    "RFArm", "RHand", "LThigh", "LShin", "LFoot", "RThigh",    "RShin", "RFoot", "LToe",  "RToe"};
const std::array<int, kMotiveBones> kMotiveBoneParents = {0,  1,  2, 3,  4,  3, 6,  7,  8,  3, 10,
                                                          11, 12, 1, 14, 15, 1, 17, 18, 16, 19};

NatNetPerformer::NatNetPerformer(const VmcPerformer& performer, bool local) : fps_(performer.fps()) {
    frames_.resize(static_cast<std::size_t>(performer.frames()));
    for (int f = 0; f < performer.frames(); ++f) {
        const std::array<PlacedPose, kHumanoidBoneCount> world = world_poses(performer.frame(f));
        MotiveFramePose& out = frames_[static_cast<std::size_t>(f)];
        for (int m = 0; m < kMotiveBones; ++m) {
            const PlacedPose& w = world[static_cast<int>(kFromBone[m])];
            const int parent = kMotiveBoneParents[m] - 1;
            if (parent < 0 || !local) {
                out.p[m] = floats(w.p);
                out.q[m] = floats(w.q);
            } else {
                const PlacedPose& up = world[static_cast<int>(kFromBone[parent])];
                out.p[m] = floats(up.q.conjugate() * (w.p - up.p));
                out.q[m] = floats((up.q.conjugate() * w.q).normalized());
            }
            if (f == 0 && parent >= 0) {
                const PlacedPose& up = world[static_cast<int>(kFromBone[parent])];
                offsets_[m] = floats(up.q.conjugate() * (w.p - up.p));
            }
        }
    }
}

std::vector<std::uint8_t> natnet_server_info_packet(const NatNetStreamLayout& l, const std::string& multicast,
                                                    int data_port) {
    Writer w;
    std::string name = "Motive";
    name.resize(256, '\0');
    w.out.insert(w.out.end(), name.begin(), name.end());
    for (int v : {l.major == 4 ? 3 : 2, l.major == 4 ? l.minor : 3, 0, 0})
        w.out.push_back(static_cast<std::uint8_t>(v));
    for (int v : {l.major, l.minor, 0, 0}) w.out.push_back(static_cast<std::uint8_t>(v));
    w.u64(10'000'000);  // high-resolution clock ticks a second
    w.u16(static_cast<std::uint16_t>(data_port));
    w.out.push_back(multicast.empty() ? 0 : 1);
    in_addr group{};
    ::inet_pton(AF_INET, multicast.empty() ? "239.255.42.99" : multicast.c_str(), &group);
    const auto* g = reinterpret_cast<const std::uint8_t*>(&group);
    w.out.insert(w.out.end(), g, g + 4);
    return w.packet(kServerInfo);
}

std::vector<std::uint8_t> natnet_model_packet(const NatNetPerformer& performer, const NatNetStreamLayout& l,
                                              int extra_skeletons) {
    const std::vector<const NatNetPerformer*> copies(static_cast<std::size_t>(extra_skeletons) + 1, &performer);
    return natnet_model_packet(copies, l);
}

std::vector<std::uint8_t> natnet_model_packet(std::span<const NatNetPerformer* const> performers,
                                              const NatNetStreamLayout& l) {
    const int extra_skeletons = static_cast<int>(performers.size()) - 1;
    const bool s = sized(l);
    Writer w;
    w.i32(3 + extra_skeletons);
    w.i32(0);  // a marker set
    std::size_t at = w.begin(s);
    w.text(l.skeleton);
    w.i32(1);
    w.text(l.skeleton + "_Marker1");
    w.end(s, at);
    w.i32(1);  // a rigid body (a wand)
    at = w.begin(s);
    rigid_body_description(w, l, "Wand", 100, -1, {0, 0, 0});
    w.end(s, at);
    for (int k = 0; k <= extra_skeletons; ++k) {
        const std::string name = k == 0 ? l.skeleton : l.skeleton + std::to_string(k + 1);
        w.i32(2);
        at = w.begin(s);
        w.text(name);
        w.i32(l.skeleton_id + k);
        w.i32(kMotiveBones);
        for (int b = 0; b < kMotiveBones; ++b)
            rigid_body_description(w, l, bone_name(l, name, b), b + 1, kMotiveBoneParents[b],
                                   performers[static_cast<std::size_t>(k)]->offsets()[b]);
        w.end(s, at);
    }
    return w.packet(kModelDef);
}

std::vector<std::uint8_t> natnet_frame_packet(const MotiveFramePose& pose, std::int32_t number, double timestamp,
                                              const NatNetStreamLayout& l, int extra_skeletons) {
    const std::vector<const MotiveFramePose*> copies(static_cast<std::size_t>(extra_skeletons) + 1, &pose);
    return natnet_frame_packet(copies, number, timestamp, l);
}

std::vector<std::uint8_t> natnet_frame_packet(std::span<const MotiveFramePose* const> poses, std::int32_t number,
                                              double timestamp, const NatNetStreamLayout& l, std::uint16_t params) {
    const int extra_skeletons = static_cast<int>(poses.size()) - 1;
    const bool s = sized(l);
    Writer w;
    w.i32(number);
    w.i32(1);  // marker sets: one, without markers
    std::size_t at = w.begin(s);
    w.text(l.skeleton);
    w.i32(0);
    w.end(s, at);
    w.i32(0);  // unlabeled markers
    at = w.begin(s);
    w.end(s, at);
    w.i32(1);  // rigid bodies: the wand
    at = w.begin(s);
    rigid_body(w, 100, {0.5f, 1.0f, 0.5f}, {0, 0, 0, 1});
    w.end(s, at);
    w.i32(1 + extra_skeletons);
    at = w.begin(s);
    for (int k = 0; k <= extra_skeletons; ++k) {
        const std::int32_t id = l.skeleton_id + k;
        w.i32(id);
        w.i32(kMotiveBones);
        const MotiveFramePose& pose = *poses[static_cast<std::size_t>(k)];
        for (int b = 0; b < kMotiveBones; ++b) rigid_body(w, (id << 16) | (b + 1), pose.p[b], pose.q[b]);
    }
    w.end(s, at);
    if (s) {  // assets
        w.i32(0);
        at = w.begin(s);
        w.end(s, at);
    }
    w.i32(1);  // labeled markers: one
    at = w.begin(s);
    w.i32((l.skeleton_id << 16) | 1);
    for (float c : {0.1f, 1.2f, 0.3f, 0.014f}) w.f32(c);
    w.u16(0x08);  // has a model
    w.f32(0.0002f);
    w.end(s, at);
    for (int k = 0; k < 2; ++k) {  // force plates, devices: none
        w.i32(0);
        at = w.begin(s);
        w.end(s, at);
    }
    w.i32(0);  // time code
    w.i32(0);
    w.f64(timestamp);
    const auto ticks = static_cast<std::uint64_t>(timestamp * 1e7);
    for (std::uint64_t t : {ticks, ticks + 20000, ticks + 30000}) w.u64(t);  // mid-exposure, received, transmit
    if (s) {
        w.i32(static_cast<std::int32_t>(timestamp));
        w.i32(0);
    }
    w.u16(params);
    w.i32(0);  // end of data
    return w.packet(kFrameOfData);
}

namespace {

struct Client {
    sockaddr_storage address{};
    socklen_t size = 0;
    std::chrono::steady_clock::time_point heard;
};

class CommandPort {
public:
    CommandPort(const std::string& host, int port) {
        addrinfo hints{};
        hints.ai_family = AF_UNSPEC;
        hints.ai_socktype = SOCK_DGRAM;
        hints.ai_flags = AI_PASSIVE;
        addrinfo* ai = nullptr;
        if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &ai) != 0 || !ai)
            throw Error("cannot resolve '" + host + "'");
        fd_ = ::socket(ai->ai_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        const bool bound = fd_ >= 0 && ::bind(fd_, ai->ai_addr, ai->ai_addrlen) == 0;
        freeaddrinfo(ai);
        if (!bound) {
            const std::string reason = std::strerror(errno);
            if (fd_ >= 0) ::close(fd_);
            throw Error(fmt::format("cannot listen on {}:{} (UDP): {}", host, port, reason));
        }
        sockaddr_storage a{};
        socklen_t len = sizeof a;
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
        port_ = ntohs(a.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&a)->sin6_port
                                              : reinterpret_cast<sockaddr_in*>(&a)->sin_port);
    }
    ~CommandPort() { ::close(fd_); }
    int port() const { return port_; }
    // Answers what came within timeout_ms.
    void serve(int timeout_ms, const std::vector<std::uint8_t>& info, const std::vector<std::uint8_t>& model,
               const NatNetStreamLayout& layout) {
        pollfd p{fd_, POLLIN, 0};
        while (::poll(&p, 1, timeout_ms) > 0) {
            timeout_ms = 0;
            std::uint8_t buf[2048];
            Client from;
            from.size = sizeof from.address;
            const ssize_t n =
                ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from.address), &from.size);
            if (n < 4) continue;
            from.heard = std::chrono::steady_clock::now();
            const std::uint16_t id = static_cast<std::uint16_t>(buf[0] | (buf[1] << 8));
            Client* known = find(from);
            if (id == kConnect) {
                if (!known) clients_.push_back(from), ++connected_;
                reply(from, info);
            } else if (id == kRequestModelDef) {
                reply(from, model);
            } else if (id == kKeepAlive) {
            } else if (id == kDisconnect) {
                if (known) clients_.erase(clients_.begin() + (known - clients_.data()));
                known = nullptr;
            } else if (id == kRequest && n > 4 &&
                       std::string_view(reinterpret_cast<char*>(buf + 4),
                                        strnlen(reinterpret_cast<char*>(buf + 4), static_cast<std::size_t>(n - 4))) ==
                           "Bitstream") {
                Writer w;
                w.text(fmt::format("Bitstream,{}.{}", layout.major, layout.minor));
                reply(from, w.packet(kResponse));
            } else {
                Writer w;
                reply(from, w.packet(kUnrecognized));
            }
            if (known) known->heard = from.heard;
        }
        const auto now = std::chrono::steady_clock::now();
        std::erase_if(clients_, [&](const Client& c) { return now - c.heard > kClientTimeout; });
    }
    void send_all(const std::vector<std::uint8_t>& packet) {
        for (const Client& c : clients_) reply(c, packet);
    }
    // Frames to a multicast group from this socket's interface (loopback stays on loopback).
    void multicast_to(const std::string& group, int port) {
        Client g;
        auto* in = reinterpret_cast<sockaddr_in*>(&g.address);
        in->sin_family = AF_INET;
        in->sin_port = htons(static_cast<std::uint16_t>(port));
        if (::inet_pton(AF_INET, group.c_str(), &in->sin_addr) != 1)
            throw Error("'" + group + "' is not an IPv4 multicast address");
        g.size = sizeof(sockaddr_in);
        sockaddr_storage bound{};
        socklen_t len = sizeof bound;
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
        if (bound.ss_family == AF_INET) {
            const in_addr via = reinterpret_cast<sockaddr_in*>(&bound)->sin_addr;
            ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_IF, &via, sizeof via);
        }
        const unsigned char ttl = 1;
        ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
        group_ = g;
        multicast_ = true;
    }
    void send_frame(const std::vector<std::uint8_t>& packet) {
        if (multicast_)
            reply(group_, packet);
        else
            send_all(packet);
    }
    bool any() const { return !clients_.empty(); }
    std::int64_t connected() const { return connected_; }

private:
    Client* find(const Client& c) {
        for (Client& k : clients_)
            if (k.size == c.size && std::memcmp(&k.address, &c.address, c.size) == 0) return &k;
        return nullptr;
    }
    void reply(const Client& to, const std::vector<std::uint8_t>& packet) {
        ::sendto(fd_, packet.data(), packet.size(), 0, reinterpret_cast<const sockaddr*>(&to.address), to.size);
    }
    int fd_ = -1, port_ = 0;
    std::vector<Client> clients_;
    Client group_;
    bool multicast_ = false;
    std::int64_t connected_ = 0;
};

}  // namespace

NatNetSendCounters serve_natnet(const NatNetPerformer& performer, const std::string& host, int port,
                                const NatNetSendOptions& o, std::stop_token stop,
                                const std::function<void(int)>& listening) {
    const std::vector<const NatNetPerformer*> copies(static_cast<std::size_t>(o.extra_skeletons) + 1, &performer);
    return serve_natnet(copies, host, port, o, std::move(stop), listening);
}

NatNetSendCounters serve_natnet(std::span<const NatNetPerformer* const> performers, const std::string& host, int port,
                                const NatNetSendOptions& o, std::stop_token stop,
                                const std::function<void(int)>& listening) {
    assert(!performers.empty());
    const NatNetPerformer& performer = *performers.front();
    int frames = 0;
    for (const NatNetPerformer* p : performers) frames = std::max(frames, p->frames());
    std::vector<const MotiveFramePose*> poses(performers.size());
    CommandPort command(host, port);
    if (listening) listening(command.port());
    if (!o.multicast.empty()) command.multicast_to(o.multicast, o.data_port);
    const std::vector<std::uint8_t> info = natnet_server_info_packet(o.layout, o.multicast, o.data_port);
    const std::vector<std::uint8_t> all_model = natnet_model_packet(performers, o.layout);
    // Before the late performers walk in, Motive describes and streams the first alone.
    const bool late = o.late_from > 0 && performers.size() > 1;
    const std::vector<std::uint8_t> first_model = late ? natnet_model_packet(performers.first(1), o.layout) : all_model;
    const std::vector<std::uint8_t>* model = &first_model;
    const auto start = std::chrono::steady_clock::now();
    while (!command.any() && !stop.stop_requested()) {
        command.serve(50, info, *model, o.layout);
        if (o.wait_s > 0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(o.wait_s))
            throw Error(
                fmt::format("no NatNet client connected to {}:{} within {:g} s", host, command.port(), o.wait_s));
    }
    // The client asks for the model after the connect: a moment for it before the first frame.
    command.serve(100, info, *model, o.layout);
    NatNetSendCounters counters;
    static_cast<NetworkSendCounters&>(counters) = play_network(
        frames, performer.fps(), o, stop,
        [&](int i, std::int64_t sent, double t) {
            for (std::size_t k = 0; k < performers.size(); ++k)  // one that ended holds its last pose
                poses[k] = &performers[k]->frame(std::min(i, performers[k]->frames() - 1));
            const bool in = !late || i >= o.late_from;
            if (in) model = &all_model;
            const std::uint16_t params = late && i == o.late_from && o.flag_models_changed ? 0x02 : 0;
            return Datagrams{natnet_frame_packet(std::span(poses).first(in ? poses.size() : 1),
                                                 static_cast<std::int32_t>(sent), t, o.layout, params)};
        },
        [&](const std::vector<std::uint8_t>& d) {  // one packet a frame: requests answered before each
            command.serve(0, info, *model, o.layout);
            command.send_frame(d);
        });
    counters.clients = command.connected();
    return counters;
}

}  // namespace kinedex::sim
