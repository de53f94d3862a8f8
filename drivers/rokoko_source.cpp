#include "kinedex/drivers/rokoko_source.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"
#include "kinedex/drivers/uri_options.hpp"

namespace kinedex::drivers {
namespace {

static_assert(stream::kMaxPerformers - 1 <= RokokoDecoder::kMaxAlsoFollowed, "every follower read from one parse");

constexpr UdpStreamWording kRokokoWording{"rokoko", "datagrams", "Studio's timestamp", "pose", "poses"};

// Studio's world (Unity's axes) to the right-handed Y-up one: X mirrored.
Eigen::Vector3f right_handed(const std::array<float, 3>& p) {
    return {-p[0], p[1], p[2]};
}
Eigen::Quaternionf unity_quaternion(const std::array<float, 4>& xyzw) {
    return {xyzw[3], xyzw[0], xyzw[1], xyzw[2]};
}
Eigen::Quaternionf mirrored(const Eigen::Quaternionf& q) {
    return {q.w(), q.x(), -q.y(), -q.z()};
}
// A joint's turn from Studio's T-pose, right-handed: world rotation times the T-pose's inverse.
Eigen::Quaternionf from_t_pose(const RokokoJointPose& j, int bone) {
    return mirrored(unity_quaternion(j.q) * unity_quaternion(kRokokoTPose[bone]).conjugate()).normalized();
}

// %XX in a URI option's value is the byte XX (an actor's name may hold '&', '=' or '%').
int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}
std::string percent_decoded(const std::string& v) {
    std::string out;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i] == '%' && i + 2 < v.size() && hex_digit(v[i + 1]) >= 0 && hex_digit(v[i + 2]) >= 0) {
            out.push_back(static_cast<char>(hex_digit(v[i + 1]) * 16 + hex_digit(v[i + 2])));
            i += 2;
        } else {
            out.push_back(v[i]);
        }
    }
    return out;
}

}  // namespace

RokokoOptions parse_rokoko_uri(const std::string& rest) {
    RokokoOptions o;
    for (const auto& [k, v] : parse_listener_uri(rest, o.host, o.port, "rokoko: address")) {
        if (k == "actor") {
            o.actor = percent_decoded(v);
            if (o.actor.empty() || o.actor.size() > static_cast<std::size_t>(RokokoPose::kMaxNameBytes))
                throw Error(
                    fmt::format("rokoko: option actor='{}': a name of 1 to {} bytes", v, RokokoPose::kMaxNameBytes));
        } else if (k == "performers") {
            o.performers = static_cast<int>(uri_number(k, v, 1, stream::kMaxPerformers));
        } else if (k == "fps") {
            o.fps = uri_number(k, v, 1, 1000);
        } else if (k == "wait") {
            o.wait_s = uri_number(k, v, 0, 86400);
        } else if (k == "sender") {
            o.sender = parse_sender_address(v, "rokoko: option sender");
        } else {
            throw Error("unknown rokoko: option '" + k + "' (actor, fps, wait, sender, performers)");
        }
    }
    if (!o.actor.empty() && o.performers > 1) throw Error("rokoko: ?actor=NAME takes one actor; ?performers=N several");
    return o;
}

RokokoSource::RokokoSource(const RokokoOptions& options)
    : UdpSenderSource(options.host, options.port, options.sender, kRokokoWording),
      options_(options),
      decoder_(std::make_unique<RokokoDecoder>(static_cast<RokokoDecoder::Listener&>(*this), options.actor)) {
    wanted_performers_ = options.actor.empty() ? options.performers : 0;
    census_ = options.actor.empty();
}

RokokoSource::RokokoSource(RokokoSource& leader, const char* actor)
    : UdpSenderSource(leader, kRokokoWording), options_(leader.options_), leader_source_(&leader), leader_(false) {
    options_.actor = actor;
    if (*actor != '\0') follow(actor);
}

void RokokoSource::other_actor(const char* name) {
    if (!leader_ || !options_.actor.empty()) return;  // one actor asked for: the others are counted by the decoder
    if (std::strcmp(name, decoder_->actor()) == 0) return;  // the leader's, named twice in the datagram
    for (const auto& f : followers())
        if (std::strcmp(static_cast<const RokokoSource&>(*f).followed(), name) == 0) return;
    if (can_add_performer()) {  // while waiting
        add_performer(std::unique_ptr<RokokoSource>(new RokokoSource(*this, name)));
        return;
    }
    // Once running an actor takes a spare made at the opening; past the most a stream takes
    // it is counted.
    if (auto* spare = static_cast<RokokoSource*>(next_spare())) {
        spare->follow(name);
        take_in(*spare);
        return;
    }
    ++other_bodies_;
}

std::unique_ptr<UdpSenderSource> RokokoSource::make_spare() {
    if (!leader_) return nullptr;
    auto spare = std::unique_ptr<RokokoSource>(new RokokoSource(*this, ""));
    spare->parent_ = parent_;  // the leader's skeleton's, which the late actor's poses fit
    spare->adopted_ = adopted_;
    spare->first_fps_ = first_fps_;
    return spare;
}

void RokokoSource::follow(const char* actor) {
    // The leader's decoder reads its poses too, from the same parse (its name in fixed room:
    // no allocation, whatever its length; a name is 1 to 63 bytes, as the decoder follows).
    const std::size_t n = std::strlen(actor);
    std::memcpy(name_.data(), actor, n + 1);
    arrival_ns_ = leader_source_->arrival_ns_;  // its first pose may be in the datagram being read
    [[maybe_unused]] const bool followed =
        leader_source_->decoder_->also_follow(static_cast<RokokoDecoder::Listener&>(*this), {actor, n});
    assert(followed);  // fewer followers than kMaxPerformers - 1 <= kMaxAlsoFollowed
}

RokokoSource::RokokoSource(const RokokoOptions& options, std::stop_token stop) : RokokoSource(options) {
    wait_for_sender(stop);
}

std::string RokokoSource::heard() const {
    const RokokoCounters& c = decoder_->counters();
    if (c.datagrams == 0 && lock_.refused() == 0) return "nothing was received";
    return fmt::format(
        "{} datagrams: {} LZ4-compressed, {} not JSON of Studio's layout, {} truncated, {} of another version than "
        "JSON v3, {} lacking fields, {} lacking joints, {} with bad values, {} without {}; {} from other senders",
        c.datagrams, c.compressed, c.not_json + c.too_deep, c.truncated, c.wrong_version, c.missing_fields,
        c.missing_joints, c.bad_values, c.without_actor,
        options_.actor.empty() ? std::string("an actor") : "actor '" + options_.actor + "'", lock_.refused());
}

std::string RokokoSource::wait_stopped() const {
    return where() + ": stopped before a Rokoko Studio pose came (" + heard() + ")";
}

std::string RokokoSource::wait_timed_out() const {
    return fmt::format(
        "{}: no Rokoko Studio pose within {:g} s ({}; is Studio's Livestream on, a Custom target with data format "
        "JSON v3 sending to this port?)",
        where(), options_.wait_s, heard());
}

std::string RokokoSource::wait_notice() const {
    return where() + ": no complete pose yet: " + heard();
}

// The datagrams' own "fps" when they say it; else the timestamps over the first poses.
double RokokoSource::rate_of_early() const {
    if (first_fps_ > 0) return std::clamp(std::round(first_fps_), 1.0, 1000.0);
    const double span = early_.back().sender_time - early_.front().sender_time;
    const double fps =
        span > 0 && std::isfinite(span) ? std::round(static_cast<double>(early_.size() - 1) / span) : 60.0;
    return std::clamp(fps, 10.0, 1000.0);
}

void RokokoSource::wait_for_sender(std::stop_token stop) {
    wait_for_clock(stop, options_.fps, options_.wait_s, options_.notice);
    if (options_.actor.empty() && options_.notice && performers() == 1)
        options_.notice(fmt::format("{}: following Rokoko actor '{}', the first heard (?actor=NAME takes another)",
                                    where(), decoder_->actor()));
    if (performers() > 1 && options_.notice) {
        std::string names = fmt::format("'{}'", body_name());
        for (int k = 1; k < performers(); ++k) names += fmt::format(", '{}'", performer_name(k));
        options_.notice(
            fmt::format("{}: {} performers, Rokoko actors {}, each its own triggers (?actor=NAME takes one)", where(),
                        performers(), names));
    }
}

void RokokoSource::build_skeleton(const RokokoPose& p) {
    std::array<Eigen::Vector3d, kHumanoidBoneCount> local{};
    adopted_ = p.present;
    std::array<Eigen::Quaternionf, kHumanoidBoneCount> turn;
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        int parent = kHumanoidBones[b].parent;
        while (parent >= 0 && !adopted_[parent]) parent = kHumanoidBones[parent].parent;
        parent_[b] = parent;
        if (!adopted_[b]) continue;
        turn[b] = from_t_pose(p.bones[b], b);
        if (parent < 0) continue;
        const Eigen::Vector3f o =
            turn[parent].conjugate() * (right_handed(p.bones[b].p) - right_handed(p.bones[parent].p));
        local[b] = o.cast<double>();
    }
    adopt_humanoid(adopted_, local,
                   fmt::format("rokoko:{}:{} (actor '{}')", options_.host, socket_.port(), p.name.data()));
}

void RokokoSource::convert(const RokokoPose& p, stream::SkeletonFrame& out) const {
    float* q = identity_rotations(out);
    std::array<Eigen::Quaternionf, kHumanoidBoneCount> turn;
    for (int b = 0; b < kHumanoidBoneCount; ++b) {  // parents come first
        if (!adopted_[b]) continue;
        // A bone the first pose had and this one lacks (an optional one) turns with its parent.
        turn[b] = p.present[b] || parent_[b] < 0 ? from_t_pose(p.bones[b], b) : turn[parent_[b]];
        const int node = humanoid_.node[b];
        if (node < 0) continue;
        const Eigen::Quaternionf r = parent_[b] < 0 ? turn[b] : turn[parent_[b]].conjugate() * turn[b];
        q[4 * node] = r.w();
        q[4 * node + 1] = r.x();
        q[4 * node + 2] = r.y();
        q[4 * node + 3] = r.z();
    }
    const Eigen::Vector3f hips = right_handed(p.bones[static_cast<int>(HumanoidBone::hips)].p);
    std::copy(hips.data(), hips.data() + 3, out.channels.begin());
}

void RokokoSource::pose(const RokokoPose& p) {
    if (!have_skeleton_) {
        build_skeleton(p);
        first_fps_ = p.fps;
    }
    take(p.timestamp, p.packet, [&](stream::SkeletonFrame& out) { convert(p, out); });
}

Fault RokokoSource::decode(std::span<const std::uint8_t> datagram) {
    // A follower's poses came from the leader's decoding of the same datagram.
    return decoder_ ? decoder_->feed(datagram) : Fault{};
}

void RokokoSource::report_sender() {
    const SenderLock& l = lock_;
    const std::string who = fmt::format("Rokoko Studio sender {}, actor '{}'{}", l.owner().text(), followed(),
                                        options_.actor.empty() ? " (the first heard; ?actor=NAME takes another)" : "");
    report("connected",
           l.previous_owner().empty()
               ? who
               : fmt::format("{} (after {} was silent for {:g} s)", who, l.previous_owner().text(),
                             static_cast<double>(SenderLock::kReleaseNs) * 1e-9),
           seconds());
}

void RokokoSource::report_faults(std::int64_t now_ns) {
    if (!decoder_) return;  // a follower's faults are the leader's
    const RokokoCounters& c = decoder_->counters();
    const std::int64_t faults = c.compressed + c.not_json + c.truncated + c.too_deep + c.wrong_version +
                                c.missing_fields + c.missing_joints + c.bad_values + c.oversized + oversized_;
    if (watch_.faults_to_report(faults, now_ns))
        report("malformed",
               fmt::format("{} datagrams skipped so far (the last at byte {}, {}{}{}): {} LZ4-compressed, {} not "
                           "JSON of Studio's layout, {} truncated, {} of another version, {} lacking fields, {} "
                           "lacking joints, {} with bad values, {} oversized{}",
                           faults, last_fault_.offset(), last_fault_.field(), *last_fault_.part() ? " " : "",
                           last_fault_.part(), c.compressed, c.not_json + c.too_deep, c.truncated, c.wrong_version,
                           c.missing_fields, c.missing_joints, c.bad_values, c.oversized + oversized_, fault_reasons()),
               seconds());
}

std::vector<std::pair<std::string, std::int64_t>> RokokoSource::counters() const {
    if (!decoder_) return {};  // a follower's counters are the leader's
    const RokokoCounters& c = decoder_->counters();
    std::vector<std::pair<std::string, std::int64_t>> out = {{"datagrams", c.datagrams},
                                                             {"frames", c.frames},
                                                             {"lost", lost()},
                                                             {"late", late()},
                                                             {"compressed", c.compressed},
                                                             {"not_json", c.not_json},
                                                             {"truncated", c.truncated},
                                                             {"too_deep", c.too_deep},
                                                             {"wrong_version", c.wrong_version},
                                                             {"missing_fields", c.missing_fields},
                                                             {"missing_joints", c.missing_joints},
                                                             {"bad_values", c.bad_values},
                                                             {"without_actor", c.without_actor},
                                                             {"other_actors", c.other_actors}};
    append_stream_counters(out);
    return out;
}

}  // namespace kinedex::drivers
