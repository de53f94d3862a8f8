#include "kinedex/drivers/vmc_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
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

using quaternion::multiply;
using quaternion::Quat;
using quaternion::rotate;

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

constexpr UdpStreamWording kVmcWording{"vmc", "packets", "the sender's clock", "frame", "frames"};

}  // namespace

VmcOptions parse_vmc_uri(const std::string& rest) {
    VmcOptions o;
    for (const auto& [k, v] : parse_listener_uri(rest, o.host, o.port, "vmc: address")) {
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

VmcSource::VmcSource(const VmcOptions& options)
    : UdpSenderSource(options.host, options.port, options.sender, kVmcWording), options_(options) {}

VmcSource::VmcSource(const VmcOptions& options, std::stop_token stop) : VmcSource(options) {
    wait_for_sender(stop);
}

std::string VmcSource::heard() const {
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
}

// What is wrong when packets come but no frame: the bones missing, if that is it.
std::string VmcSource::why() const {
    const std::string missing = decoder_.missing_required();
    return missing.empty() ? heard()
                           : fmt::format(
                                 "the sender's bones lack ones the 24 standard joints need: {} (is its "
                                 "avatar humanoid, and its every bone sent?); {}",
                                 missing, heard());
}

std::string VmcSource::wait_stopped() const {
    return where() + ": stopped before a complete VMC frame came (" + why() + ")";
}

std::string VmcSource::wait_timed_out() const {
    return decoder_.counters().packets == 0
               ? fmt::format(
                     "{}: no complete VMC frame within {:g} s ({}; is the sender's VMC output on, and "
                     "sending to this port?)",
                     where(), options_.wait_s, heard())
               : fmt::format("{}: no complete VMC frame within {:g} s ({})", where(), options_.wait_s, why());
}

std::string VmcSource::wait_notice() const {
    return where() + ": no complete frame yet: " + why();
}

// The rate from the sender's clock when every early frame carried it, else from the
// arrivals.
double VmcSource::rate_of_early() const {
    const bool timed =
        std::all_of(early_.begin(), early_.end(), [](const Early& e) { return !std::isnan(e.sender_time); });
    std::vector<double> times;
    for (const Early& e : early_)
        times.push_back(timed ? e.sender_time : static_cast<double>(e.arrival_ns - early_[0].arrival_ns) * 1e-9);
    const double period = period_of(times);
    return period > 0 ? snap_rate(1.0 / period) : 60.0;
}

void VmcSource::wait_for_sender(std::stop_token stop) {
    wait_for_clock(stop, options_.fps, options_.wait_s, options_.notice);
}

void VmcSource::build_skeleton(const VmcFrame& f) {
    std::array<Eigen::Vector3d, kHumanoidBoneCount> local{};
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        const auto p = right_handed_position(f.bones[b]);
        local[b] = Eigen::Vector3d(p[0], p[1], p[2]);
    }
    adopt_humanoid(f.present, local, where());
}

void VmcSource::convert(const VmcFrame& f, stream::SkeletonFrame& out) const {
    float* q = identity_rotations(out);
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
    take(f.has_time ? f.sender_time : std::nan(""), 0, [&](stream::SkeletonFrame& out) { convert(f, out); });
}

Fault VmcSource::decode(std::span<const std::uint8_t> datagram) {
    return decoder_.feed(datagram);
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

void VmcSource::report_faults(std::int64_t now_ns) {
    const VmcCounters& c = decoder_.counters();
    const std::int64_t faults = c.malformed_packets + c.wrong_arguments + c.bad_values + c.unknown_bones + oversized_;
    if (watch_.faults_to_report(faults, now_ns))
        report("malformed",
               fmt::format("{} skipped so far: {} packets not OSC (last fault at byte {}), {} with wrong arguments, "
                           "{} bad values, {} unknown bones, {} oversized{}",
                           faults, c.malformed_packets, last_fault_.offset(), c.wrong_arguments, c.bad_values,
                           c.unknown_bones, oversized_, fault_reasons()),
               seconds());
}

std::vector<std::pair<std::string, std::int64_t>> VmcSource::counters() const {
    const VmcCounters& c = decoder_.counters();
    std::vector<std::pair<std::string, std::int64_t>> out = {{"packets", c.packets},
                                                             {"frames", c.frames},
                                                             {"lost", lost()},
                                                             {"late", late()},
                                                             {"malformed", c.malformed_packets},
                                                             {"wrong_arguments", c.wrong_arguments},
                                                             {"bad_values", c.bad_values},
                                                             {"unknown_bones", c.unknown_bones},
                                                             {"incomplete_frames", c.incomplete_frames}};
    append_stream_counters(out);
    return out;
}

}  // namespace kinedex::drivers
