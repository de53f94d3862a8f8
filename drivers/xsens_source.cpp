#include "kinedex/drivers/xsens_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/quaternion.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"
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
using S = MvnSegment;

constexpr UdpStreamWording kXsensWording{"xsens", "datagrams", "MVN's time code", "pose", "poses"};

constexpr int seg(S s) {
    return static_cast<int>(s);
}
constexpr int bone(B b) {
    return static_cast<int>(b);
}

Vec minus(const Vec& a, const Vec& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
// The least rotation turning direction a onto direction b (identity for a zero vector).
Quat turning(const Vec& a, const Vec& b) {
    const float la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    const float lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    if (!(la > 1e-6f && lb > 1e-6f)) return {1, 0, 0, 0};
    const float dot = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb);
    if (dot < -0.9999f) return {1, 0, 0, 0};  // opposite: no least rotation; leave it
    Quat q{1 + dot, (a[1] * b[2] - a[2] * b[1]) / (la * lb), (a[2] * b[0] - a[0] * b[2]) / (la * lb),
           (a[0] * b[1] - a[1] * b[0]) / (la * lb)};
    const float n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (float& c : q) c /= n;
    return q;
}

}  // namespace

const std::array<int, kMvnSegmentCount> kMvnHumanoidBone = {bone(B::hips),
                                                            bone(B::spine),
                                                            -1,
                                                            bone(B::chest),
                                                            bone(B::upper_chest),
                                                            bone(B::neck),
                                                            bone(B::head),
                                                            bone(B::right_shoulder),
                                                            bone(B::right_upper_arm),
                                                            bone(B::right_lower_arm),
                                                            bone(B::right_hand),
                                                            bone(B::left_shoulder),
                                                            bone(B::left_upper_arm),
                                                            bone(B::left_lower_arm),
                                                            bone(B::left_hand),
                                                            bone(B::right_upper_leg),
                                                            bone(B::right_lower_leg),
                                                            bone(B::right_foot),
                                                            bone(B::right_toes),
                                                            bone(B::left_upper_leg),
                                                            bone(B::left_lower_leg),
                                                            bone(B::left_foot),
                                                            bone(B::left_toes)};

XsensOptions parse_xsens_uri(const std::string& rest) {
    XsensOptions o;
    for (const auto& [k, v] : parse_listener_uri(rest, o.host, o.port, "xsens: address")) {
        if (k == "actor")
            o.actor = static_cast<int>(uri_number(k, v, 0, 255));
        else if (k == "performers")
            o.performers = static_cast<int>(uri_number(k, v, 1, stream::kMaxPerformers));
        else if (k == "fps")
            o.fps = uri_number(k, v, 1, 1000);
        else if (k == "wait")
            o.wait_s = uri_number(k, v, 0, 86400);
        else if (k == "sender")
            o.sender = parse_sender_address(v, "xsens: option sender");
        else
            throw Error("unknown xsens: option '" + k + "' (actor, fps, wait, sender, performers)");
    }
    if (o.actor >= 0 && o.performers > 1) throw Error("xsens: ?actor=ID takes one character; ?performers=N several");
    return o;
}

XsensSource::XsensSource(const XsensOptions& options)
    : UdpSenderSource(options.host, options.port, options.sender, kXsensWording),
      options_(options),
      decoder_(*this, options.actor) {
    wanted_performers_ = options.actor < 0 ? options.performers : 0;
    census_ = options.actor < 0;
}

XsensSource::XsensSource(XsensSource& leader, int character)
    : UdpSenderSource(leader, kXsensWording), options_(leader.options_), decoder_(*this, character), leader_(false) {
    options_.actor = character;
}

void XsensSource::other_character(int character) {
    if (!leader_ || options_.actor >= 0) return;  // one character asked for: the others are counted by the decoder
    for (const auto& f : followers())
        if (static_cast<const XsensSource&>(*f).decoder_.character() == character) return;
    if (can_add_performer()) {  // while waiting
        add_performer(std::unique_ptr<XsensSource>(new XsensSource(*this, character)));
        return;
    }
    // Once running a body takes a spare made at the opening (making one would allocate on
    // this thread); past the most a stream takes it is counted.
    if (auto* spare = static_cast<XsensSource*>(next_spare())) {
        spare->follow(character);
        take_in(*spare);
        return;
    }
    ++other_bodies_;
}

std::unique_ptr<UdpSenderSource> XsensSource::make_spare() {
    if (!leader_) return nullptr;
    auto spare = std::unique_ptr<XsensSource>(new XsensSource(*this, -1));
    spare->spine_carries_ = spine_carries_;  // the leader's skeleton's, which the late body's poses fit
    return spare;
}

void XsensSource::follow(int character) {
    // A decoder of its own for the character, in place: no allocation.
    std::destroy_at(&decoder_);
    std::construct_at(&decoder_, static_cast<XsensDecoder::Listener&>(*this), character);
}

std::string_view XsensSource::body_name() const {
    const auto [end, error] =
        std::to_chars(character_name_.data(), character_name_.data() + character_name_.size(), decoder_.character());
    (void)error;  // an int fits in 12 characters
    return {character_name_.data(), static_cast<std::size_t>(end - character_name_.data())};
}

XsensSource::XsensSource(const XsensOptions& options, std::stop_token stop) : XsensSource(options) {
    wait_for_sender(stop);
}

std::string XsensSource::heard() const {
    const XsensCounters& c = decoder_.counters();
    if (c.datagrams == 0 && lock_.refused() == 0) return "nothing was received";
    return fmt::format(
        "{} datagrams: {} not MVN's (MXTP), {} truncated, {} of a wrong size, {} with bad values, {} of other "
        "message types than the pose as quaternions (02), {} of other characters than {}, {} incomplete poses; {} "
        "from other senders",
        c.datagrams, c.not_mxtp, c.truncated, c.wrong_sizes, c.bad_values, c.other_types, c.other_characters,
        options_.actor >= 0 ? fmt::format("character {}", options_.actor) : std::string("the first heard"),
        c.incomplete_poses, lock_.refused());
}

std::string XsensSource::wait_stopped() const {
    return where() + ": stopped before an MVN pose came (" + heard() + ")";
}

std::string XsensSource::wait_timed_out() const {
    return fmt::format(
        "{}: no MVN pose within {:g} s ({}; is MVN's Network Streamer on, sending \"Position + Orientation "
        "(Quaternion)\" over UDP to this port?)",
        where(), options_.wait_s, heard());
}

std::string XsensSource::wait_notice() const {
    return where() + ": no complete pose yet: " + heard();
}

// Samples counted over MVN's time code (ms) across the first poses, to the nearest frame a
// second: poses lost on the way are still counted by the sample counter.
double XsensSource::rate_of_early() const {
    const double span = early_.back().sender_time - early_.front().sender_time;
    const auto samples = static_cast<std::uint32_t>(early_.back().sample - early_.front().sample);
    const double fps = span > 0 ? std::round(static_cast<double>(samples) / span) : 60.0;
    return std::clamp(fps, 10.0, 1000.0);
}

void XsensSource::wait_for_sender(std::stop_token stop) {
    wait_for_clock(stop, options_.fps, options_.wait_s, options_.notice);
    if (options_.actor < 0 && options_.notice && performers() == 1)
        options_.notice(fmt::format("{}: following MVN character {}, the first heard (?actor=ID takes another)",
                                    where(), decoder_.character()));
    if (performers() > 1 && options_.notice) {
        std::string ids(body_name());
        for (int k = 1; k < performers(); ++k) ids += ", " + performer_name(k);
        options_.notice(fmt::format("{}: {} performers, MVN characters {}, each its own triggers (?actor=ID takes one)",
                                    where(), performers(), ids));
    }
}

void XsensSource::build_skeleton(const MvnPose& p) {
    std::array<bool, kHumanoidBoneCount> present{};
    std::array<Eigen::Vector3d, kHumanoidBoneCount> local{};
    std::array<Vec, kMvnSegmentCount> at;
    std::array<Quat, kMvnSegmentCount> turn;
    for (int s = 0; s < kMvnSegmentCount; ++s) {
        at[s] = mvn_to_y_up(p.segments[s].p);
        turn[s] = mvn_to_y_up(p.segments[s].q);
    }
    std::array<int, kHumanoidBoneCount> segment_of;
    segment_of.fill(-1);
    for (int s = 0; s < kMvnSegmentCount; ++s)
        if (kMvnHumanoidBone[s] >= 0) segment_of[kMvnHumanoidBone[s]] = s;
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        const int s = segment_of[b];
        if (s < 0) continue;
        present[b] = true;
        const int parent = kHumanoidBones[b].parent;
        if (parent < 0) continue;
        const int ps = segment_of[parent];
        const Vec o = rotate(conjugate(turn[ps]), minus(at[s], at[ps]));
        local[b] = Eigen::Vector3d(o[0], o[1], o[2]);
    }
    spine_carries_ = rotate(conjugate(turn[seg(S::l5)]), minus(at[seg(S::t12)], at[seg(S::l5)]));
    adopt_humanoid(present, local,
                   fmt::format("xsens:{}:{} (character {})", options_.host, socket_.port(), p.character));
}

void XsensSource::convert(const MvnPose& p, stream::SkeletonFrame& out) const {
    float* q = identity_rotations(out);
    std::array<Quat, kHumanoidBoneCount> world;
    for (int s = 0; s < kMvnSegmentCount; ++s)
        if (kMvnHumanoidBone[s] >= 0) world[kMvnHumanoidBone[s]] = mvn_to_y_up(p.segments[s].q);
    // The spine bone stands for L5 and L3: L5 turned so that it carries T12 where it is.
    const Vec l5 = mvn_to_y_up(p.segments[seg(S::l5)].p), t12 = mvn_to_y_up(p.segments[seg(S::t12)].p);
    Quat& spine = world[bone(B::spine)];
    spine = multiply(turning(rotate(spine, spine_carries_), minus(t12, l5)), spine);
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        const int node = humanoid_.node[b];
        if (node < 0) continue;
        const int parent = kHumanoidBones[b].parent;
        const Quat r = parent < 0 ? world[b] : multiply(conjugate(world[parent]), world[b]);
        std::copy(r.begin(), r.end(), q + 4 * node);
    }
    const Vec hips = mvn_to_y_up(p.segments[seg(S::pelvis)].p);
    std::copy(hips.begin(), hips.end(), out.channels.begin());
}

void XsensSource::pose(const MvnPose& p) {
    if (!have_skeleton_) build_skeleton(p);
    take(static_cast<double>(p.time_ms) * 1e-3, p.sample, [&](stream::SkeletonFrame& out) { convert(p, out); });
}

Fault XsensSource::decode(std::span<const std::uint8_t> datagram) {
    return decoder_.feed(datagram);
}

void XsensSource::report_sender() {
    const SenderLock& l = lock_;
    const std::string who = fmt::format("MVN sender {}, character {}{}", l.owner().text(), decoder_.character(),
                                        options_.actor >= 0 ? "" : " (the first heard; ?actor=ID takes another)");
    report("connected",
           l.previous_owner().empty()
               ? who
               : fmt::format("{} (after {} was silent for {:g} s)", who, l.previous_owner().text(),
                             static_cast<double>(SenderLock::kReleaseNs) * 1e-9),
           seconds());
}

void XsensSource::report_faults(std::int64_t now_ns) {
    const XsensCounters& c = decoder_.counters();
    const std::int64_t faults = c.not_mxtp + c.truncated + c.wrong_sizes + c.bad_values + oversized_;
    if (watch_.faults_to_report(faults, now_ns))
        report("malformed",
               fmt::format("{} datagrams skipped so far: {} not MVN's (last fault at byte {}), {} truncated, {} of a "
                           "wrong size, {} with bad values, {} oversized{}",
                           faults, c.not_mxtp, last_fault_.offset(), c.truncated, c.wrong_sizes, c.bad_values,
                           oversized_, fault_reasons()),
               seconds());
}

std::vector<std::pair<std::string, std::int64_t>> XsensSource::counters() const {
    const XsensCounters& c = decoder_.counters();
    std::vector<std::pair<std::string, std::int64_t>> out = {{"datagrams", c.datagrams},
                                                             {"frames", c.poses},
                                                             {"lost", lost()},
                                                             {"late", late()},
                                                             {"late_datagrams", c.late},
                                                             {"not_mxtp", c.not_mxtp},
                                                             {"truncated", c.truncated},
                                                             {"wrong_sizes", c.wrong_sizes},
                                                             {"bad_values", c.bad_values},
                                                             {"incomplete_poses", c.incomplete_poses},
                                                             {"other_types", c.other_types},
                                                             {"other_characters", c.other_characters},
                                                             {"sender_restarts", c.sender_restarts}};
    append_stream_counters(out);
    return out;
}

}  // namespace kinedex::drivers
