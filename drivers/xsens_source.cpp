#include "kinedex/drivers/xsens_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"
#include "kinedex/drivers/uri_options.hpp"
#include "kinedex/drivers/vmc_source.hpp"
#include "kinedex/stream/clock.hpp"

namespace kinedex::drivers {
namespace {

using Quat = std::array<float, 4>;  // w, x, y, z
using Vec = std::array<float, 3>;
using B = HumanoidBone;
using S = MvnSegment;

constexpr std::size_t kDatagramBytes = 65536;
constexpr int kEarlyFrames = 30;
constexpr std::int64_t kEarlyNs = 500'000'000;
constexpr std::int64_t kSetupNoticeNs = 500'000'000;

constexpr int seg(S s) {
    return static_cast<int>(s);
}
constexpr int bone(B b) {
    return static_cast<int>(b);
}

Quat multiply(const Quat& a, const Quat& b) {
    return {
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
Quat conjugate(const Quat& q) {
    return {q[0], -q[1], -q[2], -q[3]};
}
Vec rotate(const Quat& q, const Vec& v) {
    const Quat p = multiply(multiply(q, {0, v[0], v[1], v[2]}), conjugate(q));
    return {p[1], p[2], p[3]};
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
    const auto q = rest.find('?');
    const std::string where = rest.substr(0, q);
    if (!where.empty()) {
        const HostPort hp = parse_host_port(where, o.host, "xsens: address");
        o.host = hp.host;
        o.port = hp.port;
    }
    if (q != std::string::npos)
        for (const auto& [k, v] : parse_uri_options(rest.substr(q + 1))) {
            if (k == "actor")
                o.actor = static_cast<int>(uri_number(k, v, 0, 255));
            else if (k == "fps")
                o.fps = uri_number(k, v, 1, 1000);
            else if (k == "wait")
                o.wait_s = uri_number(k, v, 0, 86400);
            else if (k == "sender")
                o.sender = parse_sender_address(v, "xsens: option sender");
            else
                throw Error("unknown xsens: option '" + k + "' (actor, fps, wait, sender)");
        }
    return o;
}

XsensSource::XsensSource(const XsensOptions& options)
    : options_(options), socket_(options.host, options.port), decoder_(*this, options.actor), lock_(options.sender) {
    buffer_.resize(kDatagramBytes);
    early_.reserve(kEarlyFrames + 1);
    opened_ns_ = stream::now_ns();
}

XsensSource::XsensSource(const XsensOptions& options, std::stop_token stop) : XsensSource(options) {
    wait_for_sender(stop);
}

std::string XsensSource::warning() const {
    return exposure_warning(fmt::format("xsens:{}:{}", options_.host, socket_.port()), options_.host, socket_.port(),
                            options_.sender);
}

double XsensSource::seconds() const {
    return static_cast<double>(stream::now_ns() - opened_ns_) * 1e-9;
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

void XsensSource::wait_for_sender(std::stop_token stop) {
    const std::string where = fmt::format("xsens:{}:{}", options_.host, socket_.port());
    std::int64_t first_datagram_ns = 0;
    bool told = false;
    while (!clock_) {
        if (stop.stop_requested())
            throw Error(where + ": stopped before an MVN pose came (" + heard() + ")");
        if (options_.wait_s > 0 && seconds() > options_.wait_s)
            throw Error(fmt::format(
                "{}: no MVN pose within {:g} s ({}; is MVN's Network Streamer on, sending \"Position + Orientation "
                "(Quaternion)\" over UDP to this port?)",
                where, options_.wait_s, heard()));
        receive(100);
        if (!told && early_.empty() && decoder_.counters().datagrams > 0) {
            if (first_datagram_ns == 0) first_datagram_ns = arrival_ns_;
            if (stream::now_ns() - first_datagram_ns > kSetupNoticeNs) {
                told = true;
                if (options_.notice) options_.notice(where + ": no complete pose yet: " + heard());
            }
        }
        if (!have_skeleton_ || early_.empty()) continue;
        const bool enough =
            static_cast<int>(early_.size()) >= kEarlyFrames || stream::now_ns() - early_.front().arrival_ns > kEarlyNs;
        if (options_.fps > 0) {
            clock_.emplace(options_.fps);
        } else if (enough && early_.size() >= 3) {
            // Samples counted over MVN's time code (ms) across the first poses, to the nearest
            // frame a second: poses lost on the way are still counted by the sample counter.
            const double span = early_.back().sender_time - early_.front().sender_time;
            const auto samples = static_cast<std::uint32_t>(early_.back().sample - early_.front().sample);
            const double fps = span > 0 ? std::round(static_cast<double>(samples) / span) : 60.0;
            clock_.emplace(std::clamp(fps, 10.0, 1000.0));
        }
    }
    setup_.fps = clock_->fps();
    if (options_.actor < 0 && options_.notice)
        options_.notice(fmt::format("{}: following MVN character {}, the first heard (?actor=ID takes another)", where,
                                    decoder_.character()));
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
    humanoid_ = humanoid_skeleton(present, local);
    setup_.skeleton = humanoid_.skeleton;
    setup_.rig = humanoid_.rig;
    setup_.z_up = false;
    setup_.encoding = stream::FrameEncoding::local_rotations;
    setup_.units = rest_body_units(setup_.skeleton, setup_.rig);
    setup_.name = fmt::format("xsens:{}:{} (character {})", options_.host, socket_.port(), p.character);
    have_skeleton_ = true;
}

void XsensSource::convert(const MvnPose& p, stream::SkeletonFrame& out) const {
    const auto& nodes = setup_.skeleton.nodes;
    out.channel_count = rotation_frame_size(setup_.skeleton);
    float* q = out.channels.data() + kRotationFrameHeader;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        q[4 * i] = 1;
        q[4 * i + 1] = q[4 * i + 2] = q[4 * i + 3] = 0;
    }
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
    const double sender_time = static_cast<double>(p.time_ms) * 1e-3;
    if (!clock_) {
        if (early_.size() < early_.capacity()) {
            early_.push_back({{}, arrival_ns_, sender_time, p.sample});
            convert(p, early_.back().frame);
        }
        return;
    }
    const std::int64_t n = clock_->number(arrival_ns_, sender_time);
    if (n < 0 || !out_) return;
    if (const double gap = watch_.frame(arrival_ns_))
        report("resumed", fmt::format("poses again after {:.1f} s", gap), seconds());
    convert(p, scratch_);
    scratch_.index = n;
    scratch_.received_ns = arrival_ns_;
    if (!out_->try_push(scratch_)) ++dropped_by_pipeline_;
}

void XsensSource::receive(int timeout_ms) {
    bool truncated = false;
    SenderAddress from;
    const int n = socket_.receive_from(buffer_.data(), buffer_.size(), timeout_ms, truncated, from);
    if (n <= 0) return;
    arrival_ns_ = stream::now_ns();
    switch (lock_.admit(from, arrival_ns_)) {
        case SenderLock::Verdict::refused:
            return;  // counted by the lock, never decoded
        case SenderLock::Verdict::taken:
            if (!lock_.previous_owner().empty()) {
                decoder_.restart();
                if (clock_) clock_->restart();
            }
            if (out_) report_sender();
            break;
        case SenderLock::Verdict::owner:
            break;
    }
    if (truncated) {
        ++oversized_;
        return;
    }
    std::size_t offset = 0;
    if (!decoder_.feed({buffer_.data(), static_cast<std::size_t>(n)}, offset)) last_error_offset_ = offset;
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

void XsensSource::report_news() {
    const XsensCounters& c = decoder_.counters();
    const std::int64_t faults = c.not_mxtp + c.truncated + c.wrong_sizes + c.bad_values + oversized_;
    const std::int64_t now = stream::now_ns();
    if (watch_.faults_to_report(faults, now))
        report(
            "malformed",
            fmt::format("{} datagrams skipped so far: {} not MVN's (last fault at byte {}), {} truncated, {} of a "
                        "wrong size, {} with bad values, {} oversized",
                        faults, c.not_mxtp, last_error_offset_, c.truncated, c.wrong_sizes, c.bad_values, oversized_),
            seconds());
    if (watch_.others_to_report(lock_.refused(), now))
        report(
            "other_sender",
            fmt::format("{} datagrams from other senders ignored so far (the last from {}): the stream is {}'s{}",
                        lock_.refused(), lock_.last_refused().text(), lock_.owner().text(),
                        lock_.pinned().empty() ? fmt::format(" until it is silent for {:g} s (?sender=ADDRESS chooses)",
                                                             static_cast<double>(SenderLock::kReleaseNs) * 1e-9)
                                               : std::string()),
            seconds());
    if (clock_ && watch_.jumps_to_report(clock_->jumps(), now))
        report("clock_jump",
               fmt::format("MVN's time code jumped {:+.1f} s ({} jumps so far): past {:g} s a jump is a new run, not "
                           "lost frames",
                           clock_->last_jump_s(), clock_->jumps(), FrameClock::kMaxJumpS),
               seconds());
    if (watch_.silence_begins(now)) report("silent", "no pose for 1 s", seconds());
}

void XsensSource::run(stream::FramePort& out, std::stop_token stop) {
    out_ = &out;
    report_sender();
    for (Early& e : early_) {
        const std::int64_t n = clock_->number(e.arrival_ns, e.sender_time);
        if (n < 0) continue;
        e.frame.index = n;
        e.frame.received_ns = e.arrival_ns;
        watch_.frame(e.arrival_ns);
        if (!out.try_push(e.frame)) ++dropped_by_pipeline_;
    }
    early_.clear();
    while (!stop.stop_requested()) {
        receive(20);
        report_news();
    }
    out_ = nullptr;
}

std::vector<std::pair<std::string, std::int64_t>> XsensSource::counters() const {
    const XsensCounters& c = decoder_.counters();
    return {{"datagrams", c.datagrams},
            {"frames", c.poses},
            {"lost", clock_ ? clock_->lost() : 0},
            {"late", clock_ ? clock_->late() : 0},
            {"late_datagrams", c.late},
            {"not_mxtp", c.not_mxtp},
            {"truncated", c.truncated},
            {"wrong_sizes", c.wrong_sizes},
            {"bad_values", c.bad_values},
            {"incomplete_poses", c.incomplete_poses},
            {"other_types", c.other_types},
            {"other_characters", c.other_characters},
            {"oversized", oversized_},
            {"other_senders", lock_.refused()},
            {"clock_jumps", clock_ ? clock_->jumps() : 0},
            {"dropped_by_pipeline", dropped_by_pipeline_}};
}

}  // namespace kinedex::drivers
