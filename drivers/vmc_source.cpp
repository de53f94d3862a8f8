#include "kinedex/drivers/vmc_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"
#include "kinedex/drivers/uri_options.hpp"
#include "kinedex/stream/clock.hpp"

namespace kinedex::drivers {
namespace {

using Quat = std::array<float, 4>;  // w, x, y, z

// Unity's x, y, z, w as a right-handed w, x, y, z (core/runtime/humanoid_rig.hpp).
Quat right_handed(const UnityPose& pose) {
    Quat q{pose.q[3], pose.q[0], pose.q[1], pose.q[2]};
    mirror_x_quaternion_wxyz(q.data());
    return q;
}
std::array<float, 3> right_handed_position(const UnityPose& pose) {
    std::array<float, 3> p = pose.p;
    mirror_x_position(p.data());
    return p;
}

Quat multiply(const Quat& a, const Quat& b) {
    return {
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

std::array<float, 3> rotate(const Quat& q, const std::array<float, 3>& v) {
    const Quat p = multiply(multiply(q, {0, v[0], v[1], v[2]}), {q[0], -q[1], -q[2], -q[3]});
    return {p[1], p[2], p[3]};
}

// The rates senders run at; a measured one within 4 % of one of them is taken as it.
double snap_rate(double measured) {
    constexpr double kCommon[] = {24, 25, 30, 48, 50, 60, 72, 90, 100, 120, 144, 240};
    for (double r : kCommon)
        if (std::fabs(measured - r) <= 0.04 * r) return r;
    return std::clamp(std::round(measured), 10.0, 1000.0);
}

// The period of frames at times t[i]: the least-squares slope of t over i, which a few
// late frames (jitter, a receiver held up) move much less than they move single intervals.
double period_of(const std::vector<double>& t) {
    const double n = static_cast<double>(t.size()), mean_i = (n - 1) / 2;
    double mean_t = 0;
    for (double x : t) mean_t += x / n;
    double num = 0, den = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
        num += (static_cast<double>(i) - mean_i) * (t[i] - mean_t);
        den += (static_cast<double>(i) - mean_i) * (static_cast<double>(i) - mean_i);
    }
    return den > 0 ? num / den : 0;
}

constexpr std::size_t kDatagramBytes = 65536;
constexpr int kEarlyFrames = 30;
// Packets without a complete frame this long, and the operator is told why: a sender's
// first frames have filled in by then (a frame takes at most 1/24 s), and it is said
// within a second.
constexpr std::int64_t kSetupNoticeNs = 500'000'000;
constexpr std::int64_t kEarlyNs = 500'000'000;

}  // namespace

VmcOptions parse_vmc_uri(const std::string& rest) {
    VmcOptions o;
    const auto q = rest.find('?');
    const std::string where = rest.substr(0, q);
    if (!where.empty()) {
        const HostPort hp = parse_host_port(where, o.host, "vmc: address");
        o.host = hp.host;
        o.port = hp.port;
    }
    if (q != std::string::npos)
        for (const auto& [k, v] : parse_uri_options(rest.substr(q + 1))) {
            if (k == "fps")
                o.fps = uri_number(k, v, 1, 1000);
            else if (k == "wait")
                o.wait_s = uri_number(k, v, 0, 86400);
            else if (k == "sender")
                o.sender = parse_sender_address(v, "vmc: option sender");
            else
                throw Error("unknown vmc: option '" + k + "' (fps, wait, sender)");
        }
    return o;
}

std::string exposure_warning(const std::string& what, const std::string& host, int port, const SenderAddress& pinned) {
    if (is_loopback_host(host)) return {};
    if (!pinned.empty())
        return fmt::format(
            "{} listens beyond this computer: it takes poses only from {}, but anyone on the network who forges that "
            "address can send poses to UDP port {} that fire the triggers",
            what, pinned.text(), port);
    return fmt::format(
        "{} listens beyond this computer: anyone on the network can send poses to UDP port {} that fire the triggers, "
        "and can become the stream's sender while yours is silent (add ?sender=ADDRESS to take only your tracker's)",
        what, port);
}

VmcSource::VmcSource(const VmcOptions& options)
    : options_(options), socket_(options.host, options.port), lock_(options.sender) {
    buffer_.resize(kDatagramBytes);
    early_.reserve(kEarlyFrames + 1);
    opened_ns_ = stream::now_ns();
}

VmcSource::VmcSource(const VmcOptions& options, std::stop_token stop) : VmcSource(options) {
    wait_for_sender(stop);
}

std::string VmcSource::warning() const {
    return exposure_warning(fmt::format("vmc:{}:{}", options_.host, socket_.port()), options_.host, socket_.port(),
                            options_.sender);
}

double VmcSource::seconds() const {
    return static_cast<double>(stream::now_ns() - opened_ns_) * 1e-9;
}

void VmcSource::wait_for_sender(std::stop_token stop) {
    const std::string where = fmt::format("vmc:{}:{}", options_.host, socket_.port());
    auto heard = [this] {
        const VmcCounters& c = decoder_.counters();
        const std::string others = lock_.refused() == 0
                                       ? std::string()
                                       : fmt::format("; {} from other senders than {}, ignored", lock_.refused(),
                                                     (lock_.owner().empty() ? lock_.pinned() : lock_.owner()).text());
        if (c.packets == 0) return "nothing was received" + others;
        return others.empty()
                   ? fmt::format(
                         "{} packets received: {} not OSC, {} with wrong arguments, {} bad values, {} unknown bones, "
                         "{} frames before every required bone had come",
                         c.packets, c.malformed_packets, c.wrong_arguments, c.bad_values, c.unknown_bones,
                         c.incomplete_frames)
                   : fmt::format("{} packets received{}", c.packets, others);
    };
    // What is wrong when packets come but no frame: the bones missing, if that is it.
    auto why = [this, &heard] {
        const std::string missing = decoder_.missing_required();
        return missing.empty() ? heard()
                               : fmt::format(
                                     "the sender's bones lack ones the 24 standard joints need: {} (is its "
                                     "avatar humanoid, and its every bone sent?); {}",
                                     missing, heard());
    };
    std::int64_t first_packet_ns = 0;
    bool told = false;
    while (!clock_) {
        if (stop.stop_requested())
            throw Error(where + ": stopped before a complete VMC frame came (" + why() + ")");
        if (options_.wait_s > 0 && seconds() > options_.wait_s)
            throw Error(
                decoder_.counters().packets == 0
                    ? fmt::format("{}: no complete VMC frame within {:g} s ({}; is the sender's VMC output on, and "
                                  "sending to this port?)",
                                  where, options_.wait_s, heard())
                    : fmt::format("{}: no complete VMC frame within {:g} s ({})", where, options_.wait_s, why()));
        try {
            receive(100);
        } catch (const Error& e) {
            throw Error(where + ": " + e.what());
        }
        // Packets but no frame for kSetupNoticeNs: said at once, not at the end of the wait.
        if (!told && early_.empty() && decoder_.counters().packets > 0) {
            if (first_packet_ns == 0) first_packet_ns = arrival_ns_;
            if (stream::now_ns() - first_packet_ns > kSetupNoticeNs) {
                told = true;
                if (options_.notice) options_.notice(where + ": no complete frame yet: " + why());
            }
        }
        if (!have_skeleton_ || early_.empty()) continue;
        const bool enough =
            static_cast<int>(early_.size()) >= kEarlyFrames || stream::now_ns() - early_.front().arrival_ns > kEarlyNs;
        if (options_.fps > 0) {
            clock_.emplace(options_.fps);
        } else if (enough && early_.size() >= 3) {
            // The rate from the sender's clock when every early frame carried it, else from
            // the arrivals.
            const bool timed =
                std::all_of(early_.begin(), early_.end(), [](const Early& e) { return !std::isnan(e.sender_time); });
            std::vector<double> times;
            for (const Early& e : early_)
                times.push_back(timed ? e.sender_time
                                      : static_cast<double>(e.arrival_ns - early_[0].arrival_ns) * 1e-9);
            const double period = period_of(times);
            clock_.emplace(period > 0 ? snap_rate(1.0 / period) : 60.0);
        }
    }
    setup_.fps = clock_->fps();
}

void VmcSource::build_skeleton(const VmcFrame& f) {
    std::array<Eigen::Vector3d, kHumanoidBoneCount> local{};
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        const auto p = right_handed_position(f.bones[b]);
        local[b] = Eigen::Vector3d(p[0], p[1], p[2]);
    }
    humanoid_ = humanoid_skeleton(f.present, local);
    setup_.skeleton = humanoid_.skeleton;
    setup_.rig = humanoid_.rig;
    setup_.z_up = false;
    setup_.encoding = stream::FrameEncoding::local_rotations;
    setup_.units = rest_body_units(setup_.skeleton, setup_.rig);
    setup_.name = fmt::format("vmc:{}:{}", options_.host, socket_.port());
    have_skeleton_ = true;
}

void VmcSource::convert(const VmcFrame& f, stream::SkeletonFrame& out) const {
    const auto& nodes = setup_.skeleton.nodes;
    out.channel_count = rotation_frame_size(setup_.skeleton);
    float* q = out.channels.data() + kRotationFrameHeader;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        q[4 * i] = 1;
        q[4 * i + 1] = q[4 * i + 2] = q[4 * i + 3] = 0;
    }
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        const int node = humanoid_.node[b];
        if (node < 0) continue;
        const Quat r = right_handed(f.bones[b]);
        std::copy(r.begin(), r.end(), q + 4 * node);
    }
    // The hips in the world: the avatar's root (at the floor) carries them.
    const int hips = humanoid_.node[static_cast<int>(HumanoidBone::hips)];
    std::array<float, 3> p = right_handed_position(f.bones[static_cast<int>(HumanoidBone::hips)]);
    if (f.has_root) {
        const Quat root = right_handed(f.root);
        const auto at = right_handed_position(f.root);
        const auto moved = rotate(root, p);
        for (int a = 0; a < 3; ++a) p[a] = at[a] + moved[a];
        const Quat world = multiply(root, right_handed(f.bones[static_cast<int>(HumanoidBone::hips)]));
        std::copy(world.begin(), world.end(), q + 4 * hips);
    }
    std::copy(p.begin(), p.end(), out.channels.begin());
}

void VmcSource::frame(const VmcFrame& f) {
    if (!have_skeleton_) build_skeleton(f);
    const double sender_time = f.has_time ? f.sender_time : std::nan("");
    if (!clock_) {
        if (early_.size() < early_.capacity()) {
            early_.push_back({{}, arrival_ns_, sender_time});
            convert(f, early_.back().frame);
        }
        return;
    }
    const std::int64_t n = clock_->number(arrival_ns_, sender_time);
    if (n < 0 || !out_) return;
    if (const double gap = watch_.frame(arrival_ns_))
        report("resumed", fmt::format("frames again after {:.1f} s", gap), seconds());
    convert(f, scratch_);
    scratch_.index = n;
    scratch_.received_ns = arrival_ns_;
    if (!out_->try_push(scratch_)) ++dropped_by_pipeline_;
}

void VmcSource::receive(int timeout_ms) {
    bool truncated = false;
    SenderAddress from;
    const int n = socket_.receive_from(buffer_.data(), buffer_.size(), timeout_ms, truncated, from);
    if (n <= 0) return;
    arrival_ns_ = stream::now_ns();
    switch (lock_.admit(from, arrival_ns_)) {
        case SenderLock::Verdict::refused:
            return;  // counted by the lock, never decoded
        case SenderLock::Verdict::taken:
            // Another sender's half-sent frame and clock are not this one's.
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

void VmcSource::report_sender() {
    const SenderLock& l = lock_;
    report("connected",
           l.previous_owner().empty()
               ? "VMC sender " + l.owner().text()
               : fmt::format("VMC sender {} (after {} was silent for {:g} s)", l.owner().text(),
                             l.previous_owner().text(), static_cast<double>(SenderLock::kReleaseNs) * 1e-9),
           seconds());
}

void VmcSource::report_news() {
    const VmcCounters& c = decoder_.counters();
    const std::int64_t faults = c.malformed_packets + c.wrong_arguments + c.bad_values + c.unknown_bones + oversized_;
    const std::int64_t now = stream::now_ns();
    if (watch_.faults_to_report(faults, now))
        report("malformed",
               fmt::format("{} skipped so far: {} packets not OSC (last fault at byte {}), {} with wrong arguments, "
                           "{} bad values, {} unknown bones, {} oversized",
                           faults, c.malformed_packets, last_error_offset_, c.wrong_arguments, c.bad_values,
                           c.unknown_bones, oversized_),
               seconds());
    if (watch_.others_to_report(lock_.refused(), now))
        report(
            "other_sender",
            fmt::format("{} packets from other senders ignored so far (the last from {}): the stream is {}'s{}",
                        lock_.refused(), lock_.last_refused().text(), lock_.owner().text(),
                        lock_.pinned().empty() ? fmt::format(" until it is silent for {:g} s (?sender=ADDRESS chooses)",
                                                             static_cast<double>(SenderLock::kReleaseNs) * 1e-9)
                                               : std::string()),
            seconds());
    if (clock_ && watch_.jumps_to_report(clock_->jumps(), now))
        report("clock_jump",
               fmt::format("the sender's clock jumped {:+.1f} s ({} jumps so far): past {:g} s a jump is a new run, "
                           "not lost frames",
                           clock_->last_jump_s(), clock_->jumps(), FrameClock::kMaxJumpS),
               seconds());
    if (watch_.silence_begins(now)) report("silent", "no frame for 1 s", seconds());
}

void VmcSource::run(stream::FramePort& out, std::stop_token stop) {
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

std::vector<std::pair<std::string, std::int64_t>> VmcSource::counters() const {
    const VmcCounters& c = decoder_.counters();
    return {{"packets", c.packets},
            {"frames", c.frames},
            {"lost", clock_ ? clock_->lost() : 0},
            {"late", clock_ ? clock_->late() : 0},
            {"malformed", c.malformed_packets},
            {"wrong_arguments", c.wrong_arguments},
            {"bad_values", c.bad_values},
            {"unknown_bones", c.unknown_bones},
            {"incomplete_frames", c.incomplete_frames},
            {"oversized", oversized_},
            {"other_senders", lock_.refused()},
            {"clock_jumps", clock_ ? clock_->jumps() : 0},
            {"dropped_by_pipeline", dropped_by_pipeline_}};
}

}  // namespace kinedex::drivers
