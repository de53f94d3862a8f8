#include "kinedex/drivers/axis_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "kinedex/core/offline/motion_setup.hpp"
#include "kinedex/core/runtime/error.hpp"
#include "kinedex/drivers/uri_options.hpp"
#include "kinedex/stream/clock.hpp"

namespace kinedex::drivers {
namespace {
constexpr std::size_t kReadBytes = AxisDecoder::kFeedBytes;
}  // namespace

AxisOptions parse_axis_uri(const std::string& rest, bool udp, const LoadOptions& load) {
    AxisOptions o;
    o.udp = udp;
    o.up = load.up;
    const auto q = rest.find('?');
    const std::string where = rest.substr(0, q);
    const std::string scheme = udp ? "axis+udp:" : "axis:";
    if (!where.empty()) {
        const HostPort hp = parse_host_port(where, o.host, scheme + " address");
        o.host = hp.host;
        o.port = hp.port;
    }
    std::string skeleton;
    if (q != std::string::npos)
        for (const auto& [k, v] : parse_uri_options(rest.substr(q + 1))) {
            if (k == "skeleton")
                skeleton = v;
            else if (k == "fps")
                o.fps = uri_number(k, v, 1, 1000);
            else if (k == "wait")
                o.wait_s = uri_number(k, v, 0, 86400);
            else if (k == "sender" && udp)
                o.sender = parse_sender_address(v, scheme + " option sender");
            else
                throw Error("unknown " + scheme + " option '" + k + "' (skeleton, fps, wait" +
                            (udp ? ", sender)" : ")"));
        }
    if (skeleton.empty())
        throw Error(scheme + rest + ": needs ?skeleton=FILE.bvh, the BVH the suit's software exports");
    o.skeleton = read_motion(skeleton, load);
    if (o.skeleton.skeleton.nodes.empty() || o.skeleton.skeleton.nodes[0].bone_end)
        throw Error(skeleton + ": the skeleton of an Axis stream is a BVH file");
    return o;
}

AxisSource::AxisSource(AxisOptions options, std::stop_token stop)
    : options_(std::move(options)),
      setup_(setup_for(options_.skeleton, options_.up)),
      clock_(options_.fps > 0 ? options_.fps : options_.skeleton.fps),
      lock_(options_.sender) {
    if (setup_.skeleton.channel_count > stream::kMaxChannels)
        throw Error(fmt::format("{}: {} channels, the pipeline carries at most {}", options_.skeleton.path,
                                setup_.skeleton.channel_count, stream::kMaxChannels));
    setup_.fps = clock_.fps();
    std::vector<float> rest(static_cast<std::size_t>(setup_.skeleton.channel_count), 0.0f);
    if (options_.skeleton.frames > 0) {
        const auto first = options_.skeleton.frame_values(0);
        rest.assign(first.begin(), first.end());
    }
    decoder_ =
        std::make_unique<AxisDecoder>(setup_.skeleton, std::move(rest), static_cast<AxisDecoder::Listener&>(*this));
    buffer_.resize(kReadBytes);
    scratch_.channel_count = setup_.skeleton.channel_count;
    opened_ns_ = stream::now_ns();
    const std::string where =
        fmt::format("{}{}:{}", options_.udp ? "axis+udp:" : "axis:", options_.host, options_.port);
    setup_.name = where + " (" + options_.skeleton.path + ")";
    if (options_.udp) {
        udp_.emplace(options_.host, options_.port);
        return;
    }
    if (!connect(stop, options_.wait_s))
        throw Error(where + ": " +
                    (stop.stop_requested() ? std::string("stopped before the server accepted")
                                           : "no server accepted (is the BVH broadcast on, over TCP, "
                                             "to this port?)"));
}

std::string AxisSource::warning() const {
    if (!udp_) return {};
    const std::string what = fmt::format("axis+udp:{}:{}", options_.host, udp_->port());
    if (is_loopback_host(options_.host)) return {};
    return options_.sender.empty()
               ? fmt::format(
                     "{} listens beyond this computer: anyone on the network can send frames to UDP port {} "
                     "that fire the triggers, and can become the stream's sender while yours is silent (add "
                     "&sender=ADDRESS to take only your suit software's)",
                     what, udp_->port())
               : fmt::format(
                     "{} listens beyond this computer: it takes frames only from {}, but anyone on the "
                     "network who forges that address can send frames to UDP port {} that fire the triggers",
                     what, options_.sender.text(), udp_->port());
}

double AxisSource::seconds() const {
    return static_cast<double>(stream::now_ns() - opened_ns_) * 1e-9;
}

bool AxisSource::connect(const std::stop_token& stop, double wait_s) {
    auto wait = std::chrono::milliseconds(50);
    const std::int64_t start = stream::now_ns();
    while (!stop.stop_requested()) {
        try {
            tcp_.connect(options_.host, options_.port, 500);
            decoder_->clear();
            if (out_) report("connected", fmt::format("Axis server {}:{}", options_.host, options_.port), seconds());
            return true;
        } catch (const Error&) {  // not there yet: try again after the back-off
        }
        if (wait_s > 0 && static_cast<double>(stream::now_ns() - start) * 1e-9 > wait_s) return false;
        std::this_thread::sleep_for(wait);
        wait = std::min(wait * 2, std::chrono::milliseconds(1000));  // back-off
    }
    return false;
}

void AxisSource::frame(const float* channels, std::int64_t sequence) {
    // The binary form numbers its frames: the sender's clock is sequence / rate.
    const double sender_time = sequence >= 0 ? static_cast<double>(sequence) / clock_.fps() : std::nan("");
    const std::int64_t n = clock_.number(arrival_ns_, sender_time);
    if (n < 0 || !out_) return;
    if (const double gap = watch_.frame(arrival_ns_))
        report("resumed", fmt::format("frames again after {:.1f} s", gap), seconds());
    std::copy(channels, channels + scratch_.channel_count, scratch_.channels.begin());
    scratch_.index = n;
    scratch_.received_ns = arrival_ns_;
    if (!out_->try_push(scratch_)) ++dropped_by_pipeline_;
}

std::string AxisSource::last_fault() const {
    const AxisDecoder& d = *decoder_;
    const Fault& f = d.last_fault();
    if (!f) return "";
    std::string out = fmt::format("; the last: {} at byte {}", f.reason(), f.offset());
    if (f.reason() == kAxisWrongCount)
        out += fmt::format(
            " ({} values; the skeleton takes {} as its file has them, {} with displacement or {} without)",
            d.last_wrong_count(), d.file_values(), d.values_with_displacement(), d.values_without_displacement());
    return out;
}

void AxisSource::watch() {
    const std::int64_t now = stream::now_ns();
    const AxisCounters& c = decoder_->counters();
    const std::int64_t faults = c.garbage_bytes + c.wrong_counts + c.bad_values;
    if (watch_.faults_to_report(faults, now))
        report("malformed",
               fmt::format("skipped so far: {} garbage bytes, {} frames of a wrong value count, {} with bad values{}",
                           c.garbage_bytes, c.wrong_counts, c.bad_values, last_fault()),
               seconds());
    if (watch_.others_to_report(lock_.refused(), now))
        report("other_sender",
               fmt::format("{} datagrams from other senders ignored so far (the last from {}): the stream is {}'s",
                           lock_.refused(), lock_.last_refused().text(), lock_.owner().text()),
               seconds());
    if (watch_.jumps_to_report(clock_.jumps(), now))
        report("clock_jump",
               fmt::format("the sender's frame sequence jumped {:+.1f} s ({} jumps so far): past {:g} s a jump is a "
                           "new run, not lost frames",
                           clock_.last_jump_s(), clock_.jumps(), FrameClock::kMaxJumpS),
               seconds());
    if (watch_.silence_begins(now)) report("silent", "no frame for 1 s", seconds());
}

void AxisSource::receive_datagram() {
    bool truncated = false;
    SenderAddress from;
    const int n = udp_->receive_from(buffer_.data(), buffer_.size(), 20, truncated, from);
    if (n <= 0) return;
    arrival_ns_ = stream::now_ns();
    const SenderLock::Verdict verdict = lock_.admit(from, arrival_ns_);
    if (verdict == SenderLock::Verdict::refused) return;  // counted by the lock, never decoded
    if (verdict == SenderLock::Verdict::taken) {
        if (!lock_.previous_owner().empty()) clock_.restart();
        report("connected",
               lock_.previous_owner().empty()
                   ? "Axis sender " + lock_.owner().text()
                   : fmt::format("Axis sender {} (after {} was silent for {:g} s)", lock_.owner().text(),
                                 lock_.previous_owner().text(), static_cast<double>(SenderLock::kReleaseNs) * 1e-9),
               seconds());
    }
    decoder_->feed({buffer_.data(), static_cast<std::size_t>(n)});
    decoder_->end_of_datagram();
}

void AxisSource::run(stream::FramePort& out, std::stop_token stop) {
    out_ = &out;
    if (!udp_) report("connected", fmt::format("Axis server {}:{}", options_.host, options_.port), seconds());
    while (!stop.stop_requested()) {
        int n = 0;
        if (udp_) {
            receive_datagram();
        } else {
            n = tcp_.read(buffer_.data(), buffer_.size(), 20);
            if (n < 0) {
                ++disconnects_;
                tcp_.close();
                report("disconnected", fmt::format("Axis server {}:{} went away", options_.host, options_.port),
                       seconds());
                if (connect(stop, 0)) ++reconnects_;
                continue;
            }
            if (n > 0) {
                arrival_ns_ = stream::now_ns();
                decoder_->feed({buffer_.data(), static_cast<std::size_t>(n)});
            }
        }
        watch();
    }
    out_ = nullptr;
}

std::vector<std::pair<std::string, std::int64_t>> AxisSource::counters() const {
    const AxisCounters& c = decoder_->counters();
    std::vector<std::pair<std::string, std::int64_t>> out = {{"frames", c.frames},
                                                             {"lost", clock_.lost()},
                                                             {"late", clock_.late()},
                                                             {"garbage_bytes", c.garbage_bytes},
                                                             {"wrong_counts", c.wrong_counts},
                                                             {"bad_values", c.bad_values},
                                                             {"disconnects", disconnects_},
                                                             {"reconnects", reconnects_},
                                                             {"other_senders", lock_.refused()},
                                                             {"clock_jumps", clock_.jumps()},
                                                             {"dropped_by_pipeline", dropped_by_pipeline_}};
    if (udp_) out.push_back({"kernel_dropped", udp_->kernel_dropped()});  // a TCP stream loses nothing unseen
    return out;
}

}  // namespace kinedex::drivers
