#include "kinedex/drivers/natnet_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string_view>
#include <utility>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/quaternion.hpp"
#include "kinedex/drivers/uri_options.hpp"
#include "kinedex/stream/clock.hpp"

namespace kinedex::drivers {
namespace {

using quaternion::conjugate;
using quaternion::multiply;
using quaternion::Quat;
using quaternion::rotate;
using quaternion::Vec;
using B = HumanoidBone;

constexpr UdpStreamWording kNatNetWording{"natnet", "packets", "Motive's time stamp", "frame", "frames"};
// How often a unicast client tells Motive it is still there (the SDK's client sends one
// before every wait on its command socket).
constexpr std::int64_t kKeepAliveNs = 1'000'000'000;
// Motive silent this long (quit, restarted, its streaming turned off and on): a unicast
// client asks to connect again every second (a restarted Motive knows no client), and the
// next frame starts a new run whatever its number. Longer than a silence (1 s, reported
// first), as SenderLock::kReleaseNs.
constexpr std::int64_t kReconnectNs = 2'000'000'000;
// NAT_CONNECT as the SDK's C client sends it: an empty sSender (name, versions) and the
// connection options (subscribed data only: no; the stream version wanted: 0, Motive's).
constexpr std::size_t kConnectPayload = kNatNetNameBytes + 8 + 5 + 4;
// How often the opening asks again while Motive has not answered.
constexpr int kAskAgainMs = 500;
// The mean distance of the bones' positions from their offsets below which a frame's bones
// are local to their parents (Motive's "Local Rigid Bodies"): a global bone lies metres
// from its offset, a local one at it (to a marker's error).
constexpr float kLocalWithinM = 0.02f;

Vec plus(const Vec& a, const Vec& b) {
    return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
// Motive's Z-up world (its "Up Axis" set to Z) to Y up: a quarter turn about X.
Vec y_up(const Vec& p, bool z_up) {
    return z_up ? Vec{p[0], p[2], -p[1]} : p;
}
// NatNet's x, y, z, w to w, x, y, z, in the Y-up world.
Quat wxyz(const std::array<float, 4>& q, bool z_up) {
    return z_up ? Quat{q[3], q[0], q[2], -q[1]} : Quat{q[3], q[0], q[1], q[2]};
}

struct BoneNamed {
    std::string_view name;
    B bone;
};
constexpr BoneNamed kMotiveNames[] = {
    {"Hip", B::hips},
    {"Ab", B::spine},
    {"Chest", B::chest},
    {"Neck", B::neck},
    {"Head", B::head},
    {"LShoulder", B::left_shoulder},
    {"LUArm", B::left_upper_arm},
    {"LFArm", B::left_lower_arm},
    {"LHand", B::left_hand},
    {"RShoulder", B::right_shoulder},
    {"RUArm", B::right_upper_arm},
    {"RFArm", B::right_lower_arm},
    {"RHand", B::right_hand},
    {"LThigh", B::left_upper_leg},
    {"LShin", B::left_lower_leg},
    {"LFoot", B::left_foot},
    {"LToe", B::left_toes},
    {"RThigh", B::right_upper_leg},
    {"RShin", B::right_lower_leg},
    {"RFoot", B::right_foot},
    {"RToe", B::right_toes},
    {"LMiddle1", B::left_middle_proximal},
    {"RMiddle1", B::right_middle_proximal},
};
constexpr BoneNamed kFbxNames[] = {
    {"Hips", B::hips},
    {"Spine", B::spine},
    {"Spine1", B::chest},
    {"Neck", B::neck},
    {"Head", B::head},
    {"LeftShoulder", B::left_shoulder},
    {"LeftArm", B::left_upper_arm},
    {"LeftForeArm", B::left_lower_arm},
    {"LeftHand", B::left_hand},
    {"RightShoulder", B::right_shoulder},
    {"RightArm", B::right_upper_arm},
    {"RightForeArm", B::right_lower_arm},
    {"RightHand", B::right_hand},
    {"LeftUpLeg", B::left_upper_leg},
    {"LeftLeg", B::left_lower_leg},
    {"LeftFoot", B::left_foot},
    {"LeftToeBase", B::left_toes},
    {"RightUpLeg", B::right_upper_leg},
    {"RightLeg", B::right_lower_leg},
    {"RightFoot", B::right_foot},
    {"RightToeBase", B::right_toes},
    {"LeftHandMiddle1", B::left_middle_proximal},
    {"RightHandMiddle1", B::right_middle_proximal},
};
constexpr BoneNamed kBvhNames[] = {
    {"Hips", B::hips},
    {"Chest", B::spine},
    {"Chest2", B::chest},
    {"Neck", B::neck},
    {"Head", B::head},
    {"LeftCollar", B::left_shoulder},
    {"LeftShoulder", B::left_upper_arm},
    {"LeftElbow", B::left_lower_arm},
    {"LeftWrist", B::left_hand},
    {"RightCollar", B::right_shoulder},
    {"RightShoulder", B::right_upper_arm},
    {"RightElbow", B::right_lower_arm},
    {"RightWrist", B::right_hand},
    {"LeftHip", B::left_upper_leg},
    {"LeftKnee", B::left_lower_leg},
    {"LeftAnkle", B::left_foot},
    {"LeftToe", B::left_toes},
    {"RightHip", B::right_upper_leg},
    {"RightKnee", B::right_lower_leg},
    {"RightAnkle", B::right_foot},
    {"RightToe", B::right_toes},
    {"LeftFinger2", B::left_middle_proximal},
    {"RightFinger2", B::right_middle_proximal},
};

std::string_view without_prefix(std::string_view name, std::string_view skeleton) {
    if (!skeleton.empty() && name.size() > skeleton.size() + 1 && name.substr(0, skeleton.size()) == skeleton &&
        name[skeleton.size()] == '_')
        return name.substr(skeleton.size() + 1);
    return name;
}

// How many of the bones' names (name_of(i), without the asset's prefix) a convention's
// table has, and each bone's humanoid bone by it into `out` when given (no allocation).
template <std::size_t N, class NameOf>
int by_names(std::size_t n, std::string_view skeleton, NameOf&& name_of, const BoneNamed (&table)[N], int* out) {
    int matched = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const std::string_view name = without_prefix(name_of(i), skeleton);
        if (out) out[i] = -1;
        for (const BoneNamed& t : table)
            if (t.name == name) {
                if (out) out[i] = static_cast<int>(t.bone);
                ++matched;
                break;
            }
    }
    return matched;
}

// The convention most of the names are in, each bone's humanoid bone by it into out[0, n).
template <class NameOf>
void humanoid_bones_into(std::size_t n, std::string_view skeleton, NameOf&& name_of, int* out) {
    const int motive = by_names(n, skeleton, name_of, kMotiveNames, nullptr);
    const int fbx = by_names(n, skeleton, name_of, kFbxNames, nullptr);
    const int bvh = by_names(n, skeleton, name_of, kBvhNames, nullptr);
    if (motive >= fbx && motive >= bvh)
        by_names(n, skeleton, name_of, kMotiveNames, out);
    else if (fbx >= bvh)
        by_names(n, skeleton, name_of, kFbxNames, out);
    else
        by_names(n, skeleton, name_of, kBvhNames, out);
}

}  // namespace

std::vector<int> natnet_humanoid_bones(const NatNetSkeletonDescription& skeleton) {
    std::vector<int> out(skeleton.bones.size(), -1);
    humanoid_bones_into(
        skeleton.bones.size(), skeleton.name, [&](std::size_t i) { return std::string_view(skeleton.bones[i].name); },
        out.data());
    return out;
}

NatNetOptions parse_natnet_uri(const std::string& rest) {
    NatNetOptions o;
    const auto q = rest.find('?');
    const std::string where = rest.substr(0, q);
    if (!where.empty()) {
        const bool has_port =
            where.back() != ']' && where.rfind(':') != std::string::npos && where.find(':') == where.rfind(':');
        if (has_port || where.front() == '[') {
            const HostPort hp = parse_host_port(where, o.server, "natnet: server");
            o.server = hp.host;
            o.command_port = hp.port;
        } else {
            o.server = where;
        }
    }
    if (o.command_port == 0) throw Error("natnet: server '" + where + "': the command port cannot be 0");
    if (q == std::string::npos) return o;
    for (const auto& [k, v] : parse_uri_options(rest.substr(q + 1))) {
        if (k == "multicast")
            o.multicast = v.empty() ? kNatNetMulticastGroup : v;
        else if (k == "skeleton")
            o.skeleton = v;
        else if (k == "coordinates") {
            if (v != "local" && v != "global") throw Error("natnet: option coordinates='" + v + "': local or global");
            o.coordinates = v == "local" ? NatNetCoordinates::local : NatNetCoordinates::global;
        } else if (k == "up") {
            if (v != "y" && v != "z") throw Error("natnet: option up='" + v + "': y or z");
            o.z_up = v == "z";
        } else if (k == "fps")
            o.fps = uri_number(k, v, 1, 1000);
        else if (k == "wait")
            o.wait_s = uri_number(k, v, 0, 86400);
        else if (k == "data_port")
            o.data_port = static_cast<int>(uri_number(k, v, 1, 65535));
        else
            throw Error("unknown natnet: option '" + k +
                        "' (multicast, skeleton, coordinates, up, fps, wait, data_port)");
    }
    return o;
}

namespace {

std::string bind_host(const NatNetOptions& o) {
    return is_loopback_host(o.server) ? "127.0.0.1" : "0.0.0.0";
}
SenderAddress server_ip(const SenderAddress& a) {
    SenderAddress ip = a;
    ip.port = 0;  // Motive sends frames from its data socket, answers from its command port
    return ip;
}

}  // namespace

NatNetSource::NatNetSource(const NatNetOptions& options)
    : UdpSenderSource(options.multicast.empty() ? bind_host(options) : options.multicast,
                      options.multicast.empty() ? 0 : options.data_port,
                      server_ip(resolve_udp_address(options.server, options.command_port, "natnet: server")),
                      kNatNetWording),
      options_(options),
      server_address_(resolve_udp_address(options.server, options.command_port, "natnet: server")) {
    if (!options.multicast.empty()) {
        socket_.join_multicast(options.multicast, is_loopback_host(options.server) ? "127.0.0.1" : "");
        command_ = std::make_unique<UdpReceiver>(bind_host(options), 0);
        command_buffer_.resize(kNatNetHeaderBytes + 65536);
    }
    model_scratch_ = std::make_unique<NatNetSkeletonView>();
    takes_late_bodies_ = options.skeleton.empty();  // the skeletons that walk in later
    for (int& s : bone_slot_) s = -1;
}

NatNetSource::NatNetSource(NatNetSource& leader, const NatNetSkeletonDescription& skeleton)
    : UdpSenderSource(leader, kNatNetWording),
      options_(leader.options_),
      server_address_(leader.server_address_),
      info_(leader.info_),
      skeleton_(skeleton),
      leader_(false) {
    options_.skeleton = skeleton.name;
    for (int& s : bone_slot_) s = -1;
    NatNetFrameDecoder::Listener& listener = *this;
    decoder_ = std::make_unique<NatNetFrameDecoder>(listener, info_.natnet, skeleton_);
    build_skeleton();
}

NatNetSource::NatNetSource(const NatNetOptions& options, std::stop_token stop) : NatNetSource(options) {
    connect(stop);
}

void NatNetSource::send_request(NatNetMessage id, std::span<const std::uint8_t> payload) {
    std::vector<std::uint8_t> p = {static_cast<std::uint8_t>(static_cast<std::uint16_t>(id)),
                                   static_cast<std::uint8_t>(static_cast<std::uint16_t>(id) >> 8),
                                   static_cast<std::uint8_t>(payload.size()),
                                   static_cast<std::uint8_t>(payload.size() >> 8)};
    p.insert(p.end(), payload.begin(), payload.end());
    UdpReceiver& s = command_ ? *command_ : socket_;
    s.send_to(p.data(), p.size(), server_address_);
}

void NatNetSource::ask_server(std::stop_token stop) {
    const std::vector<std::uint8_t> connect(kConnectPayload, 0);
    UdpReceiver& s = command_ ? *command_ : socket_;
    std::vector<std::uint8_t> buf(65536);
    bool have_info = false;
    std::optional<NatNetModel> model;
    std::int64_t asked_ns = 0;
    while (!model) {
        if (stop.stop_requested())
            throw Error(where() + ": stopped before Motive answered on " + server_address_.text());
        if (options_.wait_s > 0 && seconds() > options_.wait_s)
            throw Error(fmt::format(
                "{}: no answer from Motive's command port {} within {:g} s ({}; is Motive's Data Streaming "
                "\"Broadcast Frame Data\" on, with the command port {} and the local interface this computer reaches?)",
                where(), server_address_.text(), options_.wait_s,
                have_info ? "its server info came, the model definitions did not" : "nothing came",
                options_.command_port));
        const std::int64_t now = stream::now_ns();
        if (now - asked_ns > std::int64_t{kAskAgainMs} * 1'000'000) {
            if (asked_ns > 0) ++command_unanswered_;  // the request before had no answer read
            asked_ns = now;
            if (!have_info)
                send_request(NatNetMessage::connect, connect);
            else
                send_request(NatNetMessage::request_model_def, {});
        }
        bool truncated = false;
        SenderAddress from;
        const int n = s.receive_from(buf.data(), buf.size(), 50, truncated, from);
        if (n <= 0 || !sender_matches(server_ip(server_address_), from)) continue;
        const std::span<const std::uint8_t> packet(buf.data(), static_cast<std::size_t>(n));
        NatNetMessage id{};
        if (truncated || natnet_header(packet, id)) {
            ++command_malformed_;
            continue;
        }
        if (id == NatNetMessage::server_info) {
            if (const Fault f = parse_natnet_server_info(packet, info_))
                throw f.error(fmt::format("{}: Motive's server info (NatNet {}.{}; 3.0 or later is read) is malformed",
                                          where(), info_.natnet.major, info_.natnet.minor));
            if (!have_info) asked_ns = 0;  // ask for the models at once (the connect was answered)
            have_info = true;
        } else if (id == NatNetMessage::model_def && have_info) {
            NatNetModel m;
            if (const Fault f = parse_natnet_model(packet, info_.natnet, m))
                throw f.error(fmt::format("{}: Motive's model definitions (NatNet {}.{}) are malformed", where(),
                                          info_.natnet.major, info_.natnet.minor));
            model = std::move(m);
        }
    }
    follow(*model);
}

void NatNetSource::follow(const NatNetModel& model) {
    skeleton_count_ = static_cast<int>(model.skeletons.size());
    if (model.skeletons.empty())
        throw Error(where() + ": Motive describes no skeleton (" + std::to_string(model.rigid_bodies) +
                    " rigid bodies, " + std::to_string(model.marker_sets) +
                    " marker sets; is a skeleton asset active, and Data Streaming's \"Skeletons\" on?)");
    const NatNetSkeletonDescription* chosen = &model.skeletons.front();
    if (!options_.skeleton.empty()) {
        chosen = nullptr;
        std::string names;
        for (const auto& s : model.skeletons) {
            if (s.name == options_.skeleton) chosen = &s;
            names += (names.empty() ? "'" : ", '") + s.name + "'";
        }
        if (!chosen)
            throw Error(where() + ": Motive has no skeleton '" + options_.skeleton + "' (it has " + names + ")");
    }
    skeleton_ = *chosen;
    NatNetFrameDecoder::Listener& listener = *this;
    decoder_ = std::make_unique<NatNetFrameDecoder>(listener, info_.natnet, skeleton_);
    build_skeleton();
    if (!options_.skeleton.empty() || skeleton_count_ == 1) return;
    // Every other skeleton a performer of its own, up to the most a stream takes.
    std::string names = fmt::format("'{}'", skeleton_.name);
    for (std::size_t k = 1; k < model.skeletons.size(); ++k) {
        if (!add_performer(std::unique_ptr<NatNetSource>(new NatNetSource(*this, model.skeletons[k])))) {
            ++other_bodies_;
            refuse(model.skeletons[k].id);
            continue;
        }
        names += fmt::format(", '{}'", model.skeletons[k].name);
    }
    if (options_.notice)
        options_.notice(fmt::format(
            "{}: {} performers, skeletons {} (?skeleton=NAME takes one){}", where(), performers(), names,
            other_bodies_ > 0
                ? fmt::format("; {} more skeletons beyond the {} a stream takes", other_bodies_, stream::kMaxPerformers)
                : std::string()));
}

bool NatNetSource::map_bones() {
    const std::size_t n = skeleton_.bones.size();
    parent_slot_.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j)
            if (j != i && skeleton_.bones[j].id == skeleton_.bones[i].parent) parent_slot_[i] = static_cast<int>(j);
    // Parents before children (a loop in the parents is refused).
    order_.clear();
    std::array<bool, kNatNetMaxBones> placed{};
    for (std::size_t round = 0; round < n && order_.size() < n; ++round)
        for (std::size_t i = 0; i < n; ++i)
            if (!placed[i] && (parent_slot_[i] < 0 || placed[static_cast<std::size_t>(parent_slot_[i])])) {
                placed[i] = true;
                order_.push_back(static_cast<int>(i));
            }
    for (int& s : bone_slot_) s = -1;
    for (std::size_t i = 0; i < n; ++i)
        if (humanoid_of_[i] >= 0 && bone_slot_[humanoid_of_[i]] < 0) bone_slot_[humanoid_of_[i]] = static_cast<int>(i);
    return order_.size() == n;
}

void NatNetSource::build_skeleton() {
    const std::size_t n = skeleton_.bones.size();
    humanoid_of_ = natnet_humanoid_bones(skeleton_);
    if (!map_bones()) throw Error(where() + ": skeleton '" + skeleton_.name + "': its bones' parents make a loop");
    // The rest pose: each bone at its parent's place plus its offset (Motive's rest pose has
    // no rotations).
    std::vector<Vec> rest(n);
    for (int i : order_) {
        const auto& b = skeleton_.bones[static_cast<std::size_t>(i)];
        const Vec off = y_up(b.offset, options_.z_up);
        rest[static_cast<std::size_t>(i)] = parent_slot_[i] < 0 ? Vec{0, 0, 0} : plus(rest[parent_slot_[i]], off);
    }
    std::array<bool, kHumanoidBoneCount> present{};
    std::array<Eigen::Vector3d, kHumanoidBoneCount> local{};
    for (int b = 0; b < kHumanoidBoneCount; ++b) present[b] = bone_slot_[b] >= 0;
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        if (!present[b]) continue;
        int parent = kHumanoidBones[b].parent;
        while (parent >= 0 && !present[parent]) parent = kHumanoidBones[parent].parent;
        if (parent < 0) continue;
        const Vec& at = rest[static_cast<std::size_t>(bone_slot_[b])];
        const Vec& up = rest[static_cast<std::size_t>(bone_slot_[parent])];
        local[b] = Eigen::Vector3d(at[0] - up[0], at[1] - up[1], at[2] - up[2]);
    }
    try {
        adopt_humanoid(
            present, local,
            fmt::format("natnet:{}:{} (skeleton '{}')", options_.server, options_.command_port, skeleton_.name));
    } catch (const Error& e) {
        throw Error(where() + ": skeleton '" + skeleton_.name + "': " + e.what() +
                    " (Data Streaming's \"Bone Naming Convention\": Motive, FBX or BVH)");
    }
}

void NatNetSource::connect(std::stop_token stop) {
    ask_server(stop);
    wait_for_clock(stop, options_.fps, options_.wait_s, options_.notice);
    if (options_.notice && options_.coordinates == NatNetCoordinates::detect)
        options_.notice(
            fmt::format("{}: the bones come {} (Motive's \"Local Rigid Bodies\" {}; ?coordinates= says "
                        "otherwise)",
                        where(), local_ ? "local to their parents" : "global", local_ ? "on" : "off"));
}

void NatNetSource::detect_coordinates(const NatNetFrame& f) {
    coordinates_known_ = true;
    if (options_.coordinates != NatNetCoordinates::detect) {
        local_ = options_.coordinates == NatNetCoordinates::local;
        return;
    }
    double sum = 0;
    int count = 0;
    for (std::size_t i = 0; i < skeleton_.bones.size(); ++i) {
        if (parent_slot_[i] < 0) continue;
        const auto& p = f.bones[i].p;
        const auto& o = skeleton_.bones[i].offset;
        sum += std::sqrt((p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) + (p[2] - o[2]) * (p[2] - o[2]));
        ++count;
    }
    local_ = count == 0 || sum / count < kLocalWithinM;
}

void NatNetSource::convert(const NatNetFrame& f, stream::SkeletonFrame& out) const {
    float* q = identity_rotations(out);
    // Every bone's world rotation and position (no allocation: at most kNatNetMaxBones).
    std::array<Quat, kNatNetMaxBones> world;
    std::array<Vec, kNatNetMaxBones> at;
    for (int i : order_) {
        const NatNetBonePose& b = f.bones[static_cast<std::size_t>(i)];
        const Quat r = wxyz(b.q, options_.z_up);
        const Vec p = y_up(b.p, options_.z_up);
        const int parent = parent_slot_[static_cast<std::size_t>(i)];
        if (!local_ || parent < 0) {
            world[i] = r;
            at[i] = p;
        } else {
            world[i] = multiply(world[parent], r);
            at[i] = plus(at[parent], rotate(world[parent], p));
        }
    }
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        const int node = humanoid_.node[b];
        if (node < 0 || bone_slot_[b] < 0) continue;  // a late skeleton without a bone the first has: at rest
        int parent = kHumanoidBones[b].parent;
        while (parent >= 0 && bone_slot_[parent] < 0) parent = kHumanoidBones[parent].parent;
        const Quat& w = world[bone_slot_[b]];
        const Quat r = parent < 0 ? w : multiply(conjugate(world[bone_slot_[parent]]), w);
        std::copy(r.begin(), r.end(), q + 4 * node);
    }
    const Vec& hips = at[bone_slot_[static_cast<int>(B::hips)]];
    std::copy(hips.begin(), hips.end(), out.channels.begin());
}

void NatNetSource::frame(const NatNetFrame& f) {
    if (!coordinates_known_) detect_coordinates(f);
    take(f.timestamp, static_cast<std::uint32_t>(f.frame_number), [&](stream::SkeletonFrame& out) { convert(f, out); });
}

Fault NatNetSource::decode(std::span<const std::uint8_t> datagram) {
    last_decoded_ns_ = arrival_ns_;
    silent_ = false;
    return decoder_ ? decoder_->feed(datagram) : Fault();
}

// Unicast: Motive's answers come to the frames' socket, from its command port.
bool NatNetSource::take_reply(std::span<const std::uint8_t> datagram, const SenderAddress& from) {
    NatNetMessage id{};
    if (!leader_ || !sender_matches(server_ip(server_address_), from) || natnet_header(datagram, id) ||
        id != NatNetMessage::model_def)
        return false;
    take_model(datagram);
    return true;
}

void NatNetSource::other_skeleton(std::int32_t id) {
    if (leader_ && options_.skeleton.empty() && !followed(id) && !refused(id)) ask_models_ = true;
}

void NatNetSource::models_changed() {
    if (leader_ && options_.skeleton.empty()) ask_models_ = true;
}

bool NatNetSource::followed(std::int32_t id) const {
    if (skeleton_.id == id) return true;
    for (const auto& f : followers())
        if (static_cast<const NatNetSource&>(*f).skeleton_.id == id) return true;
    return false;
}

bool NatNetSource::refused(std::int32_t id) const {
    return std::find(refused_.begin(), refused_.begin() + refused_count_, id) != refused_.begin() + refused_count_;
}

void NatNetSource::refuse(std::int32_t id) {
    if (refused_count_ < static_cast<int>(refused_.size()) && !refused(id)) refused_[refused_count_++] = id;
}

std::unique_ptr<UdpSenderSource> NatNetSource::make_spare() {
    if (!leader_) return nullptr;
    auto spare = std::unique_ptr<NatNetSource>(new NatNetSource(*this, skeleton_));
    // Room for any skeleton's bones and name, so that following one allocates nothing.
    spare->skeleton_.name.reserve(stream::kMaxPerformerNameBytes + 1);
    spare->skeleton_.bones.reserve(kNatNetMaxBones);
    spare->humanoid_of_.reserve(kNatNetMaxBones);
    spare->parent_slot_.reserve(kNatNetMaxBones);
    spare->order_.reserve(kNatNetMaxBones);
    NatNetFrameDecoder::Listener& listener = *spare;
    spare->decoder_ = std::make_unique<NatNetFrameDecoder>(listener, info_.natnet, skeleton_, kNatNetMaxLateBoneId + 1);
    spare->local_ = local_;  // Motive's "Local Rigid Bodies" is one setting for every skeleton
    spare->coordinates_known_ = true;
    return spare;
}

void NatNetSource::take_model(std::span<const std::uint8_t> packet) {
    struct Late final : NatNetModelReader {
        NatNetSource& source;
        explicit Late(NatNetSource& s) : source(s) {}
        void skeleton(const NatNetSkeletonView& s) override { source.take_skeleton(s); }
    } late(*this);
    ask_models_ = false;
    awaiting_model_ = false;
    if (const Fault f = read_natnet_model(packet, info_.natnet, *model_scratch_, late)) {
        ++bad_models_;
        last_fault_ = f;
        fault_tally_.add(f);
    }
}

void NatNetSource::take_skeleton(const NatNetSkeletonView& s) {
    if (!options_.skeleton.empty() || followed(s.id) || refused(s.id)) return;
    if (can_add_performer()) {  // while waiting (the opening thread): a follower made now
        const NatNetSkeletonDescription d = owned_description(s);
        try {
            add_performer(std::unique_ptr<NatNetSource>(new NatNetSource(*this, d)));
        } catch (const Error&) {  // bones that make no humanoid
            ++late_refused_;
            refuse(s.id);
        }
        return;
    }
    // Once running a skeleton takes a spare made at the opening; past the most a stream
    // takes it is counted.
    auto* spare = static_cast<NatNetSource*>(next_spare());
    if (!spare) {
        ++other_bodies_;
        refuse(s.id);
        return;
    }
    if (!spare->follow_late(s)) {
        ++late_refused_;
        refuse(s.id);
        return;
    }
    take_in(*spare);
}

bool NatNetSource::follow_late(const NatNetSkeletonView& s) {
    const auto n = static_cast<std::size_t>(s.bone_count);
    if (n == 0 || n > skeleton_.bones.capacity()) return false;
    skeleton_.bones.resize(n);  // within the room made by make_spare: no allocation
    for (std::size_t i = 0; i < n; ++i) {
        NatNetBoneDescription& b = skeleton_.bones[i];
        b.name.clear();  // the view's name is the packet's; the bones are told apart by id
        b.id = s.bones[i].id;
        b.parent = s.bones[i].parent;
        b.offset = s.bones[i].offset;
    }
    humanoid_of_.resize(n);
    humanoid_bones_into(
        n, s.name, [&](std::size_t i) { return s.bones[i].name; }, humanoid_of_.data());
    if (!map_bones() || bone_slot_[static_cast<int>(B::hips)] < 0) return false;
    if (!decoder_->follow(s.id, skeleton_.bones)) return false;
    // The name in the room reserved (a longer one is cut when latched, and counted).
    skeleton_.name.assign(s.name.substr(0, std::min(s.name.size(), skeleton_.name.capacity())));
    skeleton_.id = s.id;
    return true;
}

void NatNetSource::tick(std::int64_t now_ns) {
    const bool unicast = options_.multicast.empty();
    if (leader_ && command_) {  // multicast: Motive's answers come to the requests' socket
        bool truncated = false;
        SenderAddress from;
        const int n = command_->receive_from(command_buffer_.data(), command_buffer_.size(), 0, truncated, from);
        if (n > 0 && sender_matches(server_ip(server_address_), from)) {
            const std::span<const std::uint8_t> packet(command_buffer_.data(), static_cast<std::size_t>(n));
            NatNetMessage id{};
            if (truncated || natnet_header(packet, id))
                ++command_malformed_;
            else if (id == NatNetMessage::model_def)
                take_model(packet);
        }
    }
    if (ask_models_ && now_ns - asked_models_ns_ > std::int64_t{kAskAgainMs} * 1'000'000) {
        asked_models_ns_ = now_ns;
        if (awaiting_model_) ++command_unanswered_;  // the request before had no answer read
        awaiting_model_ = true;
        ++model_requests_;
        static constexpr std::uint8_t kRequestModelDef[4] = {
            static_cast<std::uint8_t>(NatNetMessage::request_model_def), 0, 0, 0};
        (command_ ? *command_ : socket_).send_to(kRequestModelDef, sizeof kRequestModelDef, server_address_);
    }
    if (last_decoded_ns_ > 0 && now_ns - last_decoded_ns_ > kReconnectNs) {
        if (!silent_ && decoder_) decoder_->restart();
        silent_ = true;
        if (unicast && now_ns - last_connect_ns_ > kKeepAliveNs) {
            last_connect_ns_ = now_ns;
            static constexpr auto kConnect = [] {
                std::array<std::uint8_t, kNatNetHeaderBytes + kConnectPayload> p{};
                p[2] = static_cast<std::uint8_t>(kConnectPayload);
                p[3] = static_cast<std::uint8_t>(kConnectPayload >> 8);
                return p;
            }();
            socket_.send_to(kConnect.data(), kConnect.size(), server_address_);
        }
    }
    if (!unicast || now_ns - last_keep_alive_ns_ < kKeepAliveNs) return;
    last_keep_alive_ns_ = now_ns;
    static constexpr std::uint8_t kKeepAlive[4] = {static_cast<std::uint8_t>(NatNetMessage::keep_alive), 0, 0, 0};
    socket_.send_to(kKeepAlive, sizeof kKeepAlive, server_address_);
}

std::string NatNetSource::where() const {
    return fmt::format("natnet:{}:{}", options_.server, options_.command_port);
}

std::string NatNetSource::heard() const {
    if (!decoder_) return "nothing was decoded";
    const NatNetCounters& c = decoder_->counters();
    if (c.packets == 0 && lock_.refused() == 0) return "no frame of data came";
    return fmt::format(
        "{} packets: {} truncated, {} of a wrong size, {} with bad values, {} other messages than frames, {} frames "
        "without skeleton '{}', {} whose bones are not the description's; {} from other senders",
        c.packets, c.truncated, c.wrong_sizes, c.bad_values, c.other_messages, c.no_skeleton, skeleton_.name,
        c.wrong_model, lock_.refused());
}

std::string NatNetSource::wait_stopped() const {
    return where() + ": stopped before a NatNet frame came (" + heard() + ")";
}

std::string NatNetSource::wait_timed_out() const {
    return fmt::format("{}: no frame of skeleton '{}' within {:g} s ({}; is Data Streaming's \"Skeletons\" on{}?)",
                       where(), skeleton_.name, options_.wait_s, heard(),
                       options_.multicast.empty() ? ", and its Transmission Type Unicast"
                                                  : ", its Transmission Type Multicast to " + options_.multicast);
}

std::string NatNetSource::wait_notice() const {
    return where() + ": no frame of skeleton '" + skeleton_.name + "' yet: " + heard();
}

// Frames counted over Motive's time stamps across the first frames, to the nearest frame a
// second: frames lost on the way are still counted by the frame number.
double NatNetSource::rate_of_early() const {
    const double span = early_.back().sender_time - early_.front().sender_time;
    const auto frames = static_cast<std::uint32_t>(early_.back().sample - early_.front().sample);
    const double fps = span > 0 ? std::round(static_cast<double>(frames) / span) : 120.0;
    return std::clamp(fps, 10.0, 1000.0);
}

void NatNetSource::report_sender() {
    report("connected",
           fmt::format(
               "{} {}.{}.{}.{} (NatNet {}.{}) at {}, skeleton '{}'{}; bones {}", info_.application,
               info_.application_version[0], info_.application_version[1], info_.application_version[2],
               info_.application_version[3], info_.natnet.major, info_.natnet.minor, server_address_.text(),
               skeleton_.name,
               options_.skeleton.empty() && skeleton_count_ > 1 ? " (the first; ?skeleton=NAME takes another)" : "",
               local_ ? "local to their parents" : "global"),
           seconds());
}

void NatNetSource::report_faults(std::int64_t now_ns) {
    if (!decoder_) return;
    const NatNetCounters& c = decoder_->counters();
    const std::int64_t faults = c.truncated + c.wrong_sizes + c.bad_values + c.wrong_model + oversized_;
    if (watch_.faults_to_report(faults, now_ns))
        report("malformed",
               fmt::format("{} packets skipped so far (last fault at byte {}): {} truncated, {} of a wrong size, {} "
                           "with bad values, {} whose bones are not the description's, {} oversized{}",
                           faults, last_fault_.offset(), c.truncated, c.wrong_sizes, c.bad_values, c.wrong_model,
                           oversized_, fault_reasons()),
               seconds());
}

std::vector<std::pair<std::string, std::int64_t>> NatNetSource::counters() const {
    NatNetCounters c;
    if (decoder_) c = decoder_->counters();
    const std::int64_t command_dropped = command_ ? command_->kernel_dropped() : 0;  // multicast: its own socket
    std::vector<std::pair<std::string, std::int64_t>> out = {{"packets", c.packets},
                                                             {"frames", c.frames},
                                                             {"lost", lost()},
                                                             {"late", late()},
                                                             {"late_packets", c.late},
                                                             {"truncated", c.truncated},
                                                             {"wrong_sizes", c.wrong_sizes},
                                                             {"bad_values", c.bad_values},
                                                             {"other_messages", c.other_messages},
                                                             {"no_skeleton", c.no_skeleton},
                                                             {"wrong_model", c.wrong_model},
                                                             {"sender_restarts", c.sender_restarts},
                                                             {"models_changed", c.models_changed},
                                                             {"model_requests", model_requests_},
                                                             {"late_refused", late_refused_},
                                                             {"malformed_models", bad_models_},
                                                             {"command_unanswered", command_unanswered_},
                                                             {"command_malformed", command_malformed_},
                                                             {"command_kernel_dropped", command_dropped}};
    append_stream_counters(out);
    return out;
}

}  // namespace kinedex::drivers
