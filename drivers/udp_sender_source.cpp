#include "kinedex/drivers/udp_sender_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"
#include "kinedex/drivers/uri_options.hpp"
#include "kinedex/stream/clock.hpp"

namespace kinedex::drivers {
namespace {

constexpr std::size_t kDatagramBytes = 65536;
// Datagrams without a complete frame this long, and the operator is told why: a sender's
// first frames have filled in by then (a frame takes at most 1/24 s), and it is said
// within a second.
constexpr std::int64_t kSetupNoticeNs = 500'000'000;

}  // namespace

std::map<std::string, std::string> parse_listener_uri(const std::string& rest, std::string& host, int& port,
                                                      const std::string& what) {
    const auto q = rest.find('?');
    const std::string where = rest.substr(0, q);
    if (!where.empty()) {
        const HostPort hp = parse_host_port(where, host, what);
        host = hp.host;
        port = hp.port;
    }
    if (q == std::string::npos) return {};
    return parse_uri_options(rest.substr(q + 1));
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

UdpSenderSource::UdpSenderSource(const std::string& host, int port, const SenderAddress& sender,
                                 const UdpStreamWording& wording)
    : host_(host),
      sender_(sender),
      wording_(wording),
      own_socket_(std::make_unique<UdpReceiver>(host, port)),
      socket_(*own_socket_),
      lock_(sender) {
    buffer_.resize(kDatagramBytes);
    early_.reserve(kEarlyFrames + 1);
    opened_ns_ = stream::now_ns();
}

UdpSenderSource::UdpSenderSource(UdpSenderSource& leader, const UdpStreamWording& wording)
    : host_(leader.host_), sender_(leader.sender_), wording_(wording), socket_(leader.socket_), lock_(leader.sender_) {
    early_.reserve(kEarlyFrames + 1);
    opened_ns_ = leader.opened_ns_;
}

bool UdpSenderSource::add_performer(std::unique_ptr<UdpSenderSource> body) {
    if (!can_add_performer()) return false;
    body->performer_ = performers();
    body->scratch_.performer = body->performer_;
    followers_.push_back(std::move(body));
    taken_in_.store(static_cast<int>(followers_.size()), std::memory_order_release);
    return true;
}

void UdpSenderSource::make_spares() {
    while (performer_slots() < stream::kMaxPerformers) {
        std::unique_ptr<UdpSenderSource> spare = make_spare();
        if (!spare) return;
        spare->performer_ = performer_slots();
        spare->scratch_.performer = spare->performer_;
        spare->setup_ = setup_;  // a late body's poses are made to fit this skeleton
        spare->humanoid_ = humanoid_;
        spare->have_skeleton_ = true;
        followers_.push_back(std::move(spare));
    }
}

UdpSenderSource* UdpSenderSource::next_spare() const {
    const auto taken = static_cast<std::size_t>(performers() - 1);
    return out_ && clock_ && taken < followers_.size() ? followers_[taken].get() : nullptr;
}

void UdpSenderSource::take_in(UdpSenderSource& spare) {
    assert(&spare == next_spare());
    spare.clock_.emplace(clock_->fps());
    spare.arrival_ns_ = arrival_ns_;
    ++taken_in_late_;
    latch_name(performers(), spare);
    taken_in_.fetch_add(1, std::memory_order_release);  // before its first frame is pushed
}

stream::StreamSetup UdpSenderSource::performer_setup(int performer) {
    assert(performer >= 0 && performer < performer_slots());
    return performer == 0 ? setup_ : followers_[static_cast<std::size_t>(performer - 1)]->setup_;
}

std::string UdpSenderSource::performer_name(int performer) const {
    assert(performer >= 0 && performer < performers());
    if (names_latched_.load(std::memory_order_acquire))
        return std::string(names_[static_cast<std::size_t>(performer)].view());
    return std::string(performer == 0 ? body_name() : followers_[static_cast<std::size_t>(performer - 1)]->body_name());
}

stream::PerformerName UdpSenderSource::fixed_performer_name(int performer) const {
    assert(performer >= 0 && performer < performers());
    if (names_latched_.load(std::memory_order_acquire)) return names_[static_cast<std::size_t>(performer)];
    return stream::PerformerName(performer == 0 ? body_name()
                                                : followers_[static_cast<std::size_t>(performer - 1)]->body_name());
}

void UdpSenderSource::latch_name(int performer, const UdpSenderSource& body) {
    assert(performer >= 0 && performer < stream::kMaxPerformers);
    stream::PerformerName& to = names_[static_cast<std::size_t>(performer)];
    to.assign(body.body_name());
    if (!to.cut()) return;
    if (names_cut_++ == 0)  // said once (allocates: rare)
        report("name_cut",
               fmt::format("performer {}'s name is longer than {} bytes: it goes by '{}'", performer,
                           stream::kMaxPerformerNameBytes, to.view()),
               seconds());
}

stream::SourceFault UdpSenderSource::most_frequent_fault() const {
    const FaultTally::Entry top = fault_tally_.most_frequent();
    if (top.count == 0) return {};
    std::string where = top.field;
    if (*top.part) where += std::string(where.empty() ? "" : " ") + top.part;
    where += fmt::format("{}last at byte {}", where.empty() ? "" : ", ", top.offset);
    return {top.reason, where, top.count, fault_tally_.total()};
}

std::string UdpSenderSource::fault_reasons() const {
    const stream::SourceFault f = most_frequent_fault();
    return f.count == 0 ? std::string()
                        : fmt::format("; most often {} ({}): {} of {}", f.reason, f.where, f.count, f.of);
}

std::string UdpSenderSource::where() const {
    return fmt::format("{}:{}:{}", wording_.scheme, host_, socket_.port());
}

std::string UdpSenderSource::warning() const {
    return exposure_warning(where(), host_, socket_.port(), sender_);
}

double UdpSenderSource::seconds() const {
    return static_cast<double>(stream::now_ns() - opened_ns_) * 1e-9;
}

void UdpSenderSource::adopt_humanoid(const std::array<bool, kHumanoidBoneCount>& present,
                                     const std::array<Eigen::Vector3d, kHumanoidBoneCount>& local, std::string name) {
    humanoid_ = humanoid_skeleton(present, local);
    setup_.skeleton = humanoid_.skeleton;
    setup_.rig = humanoid_.rig;
    setup_.z_up = false;
    setup_.encoding = stream::FrameEncoding::local_rotations;
    setup_.units = rest_body_units(setup_.skeleton, setup_.rig);
    setup_.name = std::move(name);
    have_skeleton_ = true;
}

float* UdpSenderSource::identity_rotations(stream::SkeletonFrame& out) const {
    const auto& nodes = setup_.skeleton.nodes;
    out.channel_count = rotation_frame_size(setup_.skeleton);
    float* q = out.channels.data() + kRotationFrameHeader;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        q[4 * i] = 1;
        q[4 * i + 1] = q[4 * i + 2] = q[4 * i + 3] = 0;
    }
    return q;
}

void UdpSenderSource::wait_for_clock(std::stop_token stop, double fps, double wait_s,
                                     const std::function<void(const std::string&)>& notice) {
    std::int64_t first_datagram_ns = 0;
    bool told = false;
    while (!clocks_known()) {
        if (stop.stop_requested()) throw Error(wait_stopped());
        if (wait_s > 0 && seconds() > wait_s) {
            if (!clock_) throw Error(wait_timed_out());
            throw Error(fmt::format("{}: {} of the {} performers asked for (?performers=N) within {:g} s", where(),
                                    performers(), wanted_performers_, wait_s));
        }
        try {
            receive(100);
        } catch (const Error& e) {
            throw Error(where() + ": " + e.what());
        }
        // Datagrams but no frame for kSetupNoticeNs: said at once, not at the end of the wait.
        if (!told && early_.empty() && datagrams_decoded() > 0) {
            if (first_datagram_ns == 0) first_datagram_ns = arrival_ns_;
            if (stream::now_ns() - first_datagram_ns > kSetupNoticeNs) {
                told = true;
                if (notice) notice(wait_notice());
            }
        }
        start_clock(fps);
        for (auto& f : followers_) f->start_clock(fps);
    }
    setup_.fps = clock_->fps();
    for (auto& f : followers_) f->setup_.fps = f->clock_->fps();
    if (census_ || takes_late_bodies_) make_spares();
}

void UdpSenderSource::start_clock(double fps) {
    if (clock_ || !have_skeleton_ || early_.empty()) return;
    const bool enough =
        static_cast<int>(early_.size()) >= kEarlyFrames || stream::now_ns() - early_.front().arrival_ns > kEarlyNs;
    if (fps > 0)
        clock_.emplace(fps);
    else if (enough && early_.size() >= 3)
        clock_.emplace(rate_of_early());
}

bool UdpSenderSource::clocks_known() const {
    if (!clock_ || performers() < wanted_performers_) return false;
    // The census: until kCensusNs after the first pose, or the early frames' room is full.
    if (census_ && wanted_performers_ == 0 && !early_.empty() && static_cast<int>(early_.size()) < kEarlyFrames &&
        stream::now_ns() - early_.front().arrival_ns < kCensusNs)
        return false;
    for (const auto& f : followers_)
        if (!f->clock_) return false;
    return true;
}

void UdpSenderSource::receive(int timeout_ms) {
    bool truncated = false;
    SenderAddress from;
    const int n = socket_.receive_from(buffer_.data(), buffer_.size(), timeout_ms, truncated, from);
    if (n <= 0) return;
    arrival_ns_ = stream::now_ns();
    if (!truncated && take_reply(std::span<const std::uint8_t>(buffer_.data(), static_cast<std::size_t>(n)), from))
        return;
    switch (lock_.admit(from, arrival_ns_)) {
        case SenderLock::Verdict::refused:
            return;  // counted by the lock, never decoded
        case SenderLock::Verdict::taken:
            // Another sender's half-sent frame and clock are not this one's.
            if (!lock_.previous_owner().empty()) {
                restart_decoder();
                if (clock_) clock_->restart();
                for (const auto& f : followers()) {
                    f->restart_decoder();
                    if (f->clock_) f->clock_->restart();
                }
            }
            if (out_) report_sender();
            break;
        case SenderLock::Verdict::owner:
            break;
    }
    if (truncated) {
        ++oversized_;
        fault_tally_.add({buffer_.size(), "larger than the receive buffer"});
        return;
    }
    const std::span<const std::uint8_t> datagram(buffer_.data(), static_cast<std::size_t>(n));
    // Every body's arrival first: a decoder may hand a follower its pose from the leader's
    // decoding (Rokoko's one parse), a spare taken in by it among them.
    for (const auto& f : followers_) f->arrival_ns_ = arrival_ns_;
    if (const Fault f = decode(datagram)) {
        last_fault_ = f;
        fault_tally_.add(f);
    }
    // The other performers' bodies in the same datagram (their faults are the leader's),
    // a body taken in or made by the leader's decoding of it among them.
    for (const auto& f : followers()) {
        f->arrival_ns_ = arrival_ns_;
        f->decode(datagram);
    }
}

void UdpSenderSource::report_resumed(double gap_s) {
    report("resumed", fmt::format("{} again after {:.1f} s", wording_.frames, gap_s), seconds());
}

void UdpSenderSource::report_news() {
    const std::int64_t now = stream::now_ns();
    report_faults(now);
    if (watch_.others_to_report(lock_.refused(), now))
        report(
            "other_sender",
            fmt::format("{} {} from other senders ignored so far (the last from {}): the stream is {}'s{}",
                        lock_.refused(), wording_.datagrams, lock_.last_refused().text(), lock_.owner().text(),
                        lock_.pinned().empty() ? fmt::format(" until it is silent for {:g} s (?sender=ADDRESS chooses)",
                                                             static_cast<double>(SenderLock::kReleaseNs) * 1e-9)
                                               : std::string()),
            seconds());
    if (clock_ && watch_.jumps_to_report(clock_->jumps(), now))
        report("clock_jump",
               fmt::format("{} jumped {:+.1f} s ({} jumps so far): past {:g} s a jump is a new run, not lost frames",
                           wording_.clock, clock_->last_jump_s(), clock_->jumps(), FrameClock::kMaxJumpS),
               seconds());
    if (watch_.silence_begins(now)) report("silent", fmt::format("no {} for 1 s", wording_.frame), seconds());
}

void UdpSenderSource::deliver_early(stream::FramePort& out) {
    for (Early& e : early_) {
        const std::int64_t n = clock_->number(e.arrival_ns, e.sender_time);
        if (n < 0) continue;
        e.frame.index = n;
        e.frame.received_ns = e.arrival_ns;
        e.frame.performer = performer_;
        watch_.frame(e.arrival_ns);
        if (!out.try_push(e.frame)) ++dropped_by_pipeline_;
    }
    early_.clear();
}

void UdpSenderSource::run(stream::FramePort& out, std::stop_token stop) {
    // The names are fixed before the first frame is pushed: a reader once running (the sink
    // thread, a viewer) reads these, never a decoder the source thread may rebuild.
    for (int k = 0; k < performers(); ++k) latch_name(k, k == 0 ? *this : *followers_[static_cast<std::size_t>(k - 1)]);
    names_latched_.store(true, std::memory_order_release);
    out_ = &out;
    for (auto& f : followers_) f->out_ = &out;
    report_sender();
    deliver_early(out);
    for (auto& f : followers_) f->deliver_early(out);
    while (!stop.stop_requested()) {
        receive(20);
        report_news();
        tick(stream::now_ns());
    }
    out_ = nullptr;
    for (auto& f : followers_) f->out_ = nullptr;
}

void UdpSenderSource::append_stream_counters(std::vector<std::pair<std::string, std::int64_t>>& out) const {
    out.insert(out.end(), {{"oversized", oversized_},
                           {"other_senders", lock_.refused()},
                           {"clock_jumps", clock_ ? clock_->jumps() : 0},
                           {"dropped_by_pipeline", dropped_by_pipeline_},
                           {"kernel_dropped", socket_.kernel_dropped()}});
    if (performers() == 1 && other_bodies_ == 0) return;
    // Several performers: the others' own counts, by name.
    out.push_back({"performers", performers()});
    out.push_back({"other_bodies", other_bodies_});
    out.push_back({"late_bodies", taken_in_late_});
    out.push_back({"names_cut", names_cut_});
    for (const auto& f : followers()) {
        const std::string name(f->body_name());
        out.insert(out.end(), {{"lost." + name, f->lost()},
                               {"late." + name, f->late()},
                               {"dropped_by_pipeline." + name, f->dropped_by_pipeline_}});
    }
}

}  // namespace kinedex::drivers
