// One UDP sender's stream of poses, the part the VMC and Xsens MVN sources share: the
// socket, the one sender it follows (SenderLock), the numbering of its frames (FrameClock,
// after the rate is known), the frames that came before it was known (delivered when the
// run begins), the run loop, and the events of a network stream (connected, resumed,
// other_sender, clock_jump, silent). A source derives from it and keeps what is its own:
// its decoder, its counters, its skeleton and conversion, its wording of the malformed
// report and of its waiting.
//
// Threads: the constructor, wait_for_clock() and setup() run on the thread that opens the
// source; run() and everything it calls (receive, take, the report_ hooks) on the
// pipeline's source thread, after the opening is done. Nothing is shared between the two
// at the same time.
#pragma once
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stop_token>
#include <string>
#include <string_view>
#include <vector>

#include "kinedex/core/runtime/fault.hpp"
#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/drivers/fault_tally.hpp"
#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/net.hpp"
#include "kinedex/drivers/sender_lock.hpp"
#include "kinedex/drivers/source_watch.hpp"
#include "kinedex/stream/source.hpp"

namespace kinedex::drivers {

// The one-line warning for a listener on `host` that the network can reach (empty for
// loopback): what anyone there can then do. `what` names the listener ("vmc:0.0.0.0:39539").
std::string exposure_warning(const std::string& what, const std::string& host, int port, const SenderAddress& pinned);

// "[ADDRESS:]PORT[?OPTIONS]" after a listener's scheme: sets host and port when given (what
// names the address in errors: "vmc: address"), and returns the options (opening thread,
// allocates; throws Error).
std::map<std::string, std::string> parse_listener_uri(const std::string& rest, std::string& host, int& port,
                                                      const std::string& what);

// The words a source's events use for its own things.
struct UdpStreamWording {
    const char* scheme;     // of the listener's name: "vmc" gives "vmc:HOST:PORT"
    const char* datagrams;  // what arrives: "packets"
    const char* clock;      // what jumps: "the sender's clock"
    const char* frame;      // "no frame for 1 s"
    const char* frames;     // "frames again after 2.0 s"
};

class UdpSenderSource : public stream::Source {
public:
    // Opening thread, allocates. The port may be 0 (a free one, tests).
    int port() const { return socket_.port(); }
    // Opening thread, allocates: the warning for a listener the network can reach; empty
    // on loopback.
    std::string warning() const;
    // Opening thread, allocates (a copy).
    stream::StreamSetup setup() override { return setup_; }
    // Several performers (docs/devices.md, "Several performers"): this source's body, then
    // the bodies it follows in the same datagrams (follow), each its own skeleton and
    // clock. Opening thread, allocate.
    int performers() const override { return 1 + taken_in_.load(std::memory_order_acquire); }
    stream::StreamSetup performer_setup(int performer) override;
    std::string performer_name(int performer) const override;
    // Once running (latched), a copy of the latched name: no allocation, any thread.
    stream::PerformerName fixed_performer_name(int performer) const override;
    // Bodies first heard once running take the spare followers made when the waiting ended
    // (make_spare; docs/devices.md, "Several performers"), up to kMaxPerformers in all.
    int performer_slots() const override { return 1 + static_cast<int>(followers_.size()); }
    // Source thread: reports the sender, delivers the early frames, then reads datagrams
    // and reports what is new until `stop`. Allocates only in the events it reports (rare).
    void run(stream::FramePort& out, std::stop_token stop) final;
    bool live() const final { return true; }
    stream::SourceFault most_frequent_fault() const override;

protected:
    // Opening thread, allocates: binds host:port (throws Error when taken).
    UdpSenderSource(const std::string& host, int port, const SenderAddress& sender, const UdpStreamWording& wording);
    // Opening thread: another body of `leader`'s datagrams, handed to add_performer(): it reads
    // nothing itself (the leader's socket, sender and reports are the stream's); it decodes
    // each datagram the leader admits, with its own decoder, skeleton and clock.
    UdpSenderSource(UdpSenderSource& leader, const UdpStreamWording& wording);

    // Opening thread, while waiting (from a decoder's hook, allocates): the leader follows
    // `body` too, as performer performers(). false, and nothing followed, once running or
    // with stream::kMaxPerformers followed already.
    bool add_performer(std::unique_ptr<UdpSenderSource> body);
    // Whether add_performer would take one more (any thread, no allocation): ask before
    // making the body, which allocates.
    bool can_add_performer() const { return out_ == nullptr && performers() < stream::kMaxPerformers; }
    // The bodies followed besides this one, in performer order (performer 1 on): those
    // taken in; the spares after them are not.
    std::span<const std::unique_ptr<UdpSenderSource>> followers() const {
        return std::span(followers_).first(static_cast<std::size_t>(performers() - 1));
    }
    // Opening thread, once the clocks are known, with several bodies possible (census_): a
    // follower of no body yet, with this source's skeleton (a late body's poses are made to
    // fit it), for a body first heard once running; null when the source takes none late.
    // Allocates.
    virtual std::unique_ptr<UdpSenderSource> make_spare() { return nullptr; }
    // Source thread, while running (from a decoder's hook): the next spare follower, for the
    // derived source to set to the body heard, then take_in(); null when there is none
    // left (or before running: add_performer then). No allocation.
    UdpSenderSource* next_spare() const;
    // Source thread: the spare from next_spare() follows its body from this datagram on, on
    // a clock of its own at this stream's rate. No allocation.
    void take_in(UdpSenderSource& spare);
    // The name this source's body goes by as a performer (performer_name): an actor's or
    // skeleton's name, MVN's character id; a view of the body's own storage (no allocation:
    // the source thread latches a late body's).
    virtual std::string_view body_name() const { return {}; }

    // Opening thread, allocates: reads datagrams until the rate is known: `fps` when given,
    // else measured over the first kEarlyFrames frames or kEarlyNs (rate_of_early). Throws
    // Error on `stop`, on wait_s passing (0: no limit) and on a socket's failure.
    void wait_for_clock(std::stop_token stop, double fps, double wait_s,
                        const std::function<void(const std::string&)>& notice);

    // What the waiting says, in the source's words (opening thread, allocate).
    virtual std::string wait_stopped() const = 0;    // the error when `stop` came first
    virtual std::string wait_timed_out() const = 0;  // the error when wait_s passed first
    virtual std::string wait_notice() const = 0;     // the line when datagrams but no frame came
    // The rate from the early frames (at least 3) when no fps was given (opening thread).
    virtual double rate_of_early() const = 0;

    // Hooks of the derived source, called on whichever thread reads (receive).
    // Decodes one datagram from the sender; the decoder's fault when it was malformed.
    // Must not allocate once running.
    virtual Fault decode(std::span<const std::uint8_t> datagram) = 0;
    // A datagram the source takes before the sender lock sees it (NatNet's answers from
    // Motive's command port, whose port is not the frames' sender's): true when taken, and
    // then neither admitted nor decoded. No allocation once running.
    virtual bool take_reply(std::span<const std::uint8_t> /*datagram*/, const SenderAddress& /*from*/) { return false; }
    // Forgets a half-decoded frame: the sender changed.
    virtual void restart_decoder() = 0;
    // The datagrams decoded so far (the waiting's notice comes once some came).
    virtual std::int64_t datagrams_decoded() const = 0;
    // Reports "connected" for lock_.owner() (source thread; allocates, rare).
    virtual void report_sender() = 0;
    // Reports "malformed" when watch_.faults_to_report says so (source thread, once per
    // datagram read; allocates only when it reports).
    virtual void report_faults(std::int64_t now_ns) = 0;
    // Source thread, once per datagram read or wait (at least every 20 ms): what a source
    // sends its sender meanwhile (NatNet's keep-alive). No allocation.
    virtual void tick(std::int64_t /*now_ns*/) {}

    // Per frame, from the decoder's listener (either thread; no allocation once running):
    // before the rate is known, keeps the frame for run() (up to kEarlyFrames + 1); after,
    // numbers it, reports a resumption and pushes it (counted when the pipeline is full).
    // convert(frame) writes the frame's channels.
    template <class Convert>
    void take(double sender_time, std::uint32_t sample, Convert&& convert) {
        if (!clock_) {
            if (early_.size() < static_cast<std::size_t>(kEarlyFrames) + 1) {
                early_.push_back({{}, arrival_ns_, sender_time, sample});
                convert(early_.back().frame);
            }
            return;
        }
        const std::int64_t n = clock_->number(arrival_ns_, sender_time);
        if (n < 0 || !out_) return;
        if (const double gap = watch_.frame(arrival_ns_)) report_resumed(gap);
        convert(scratch_);
        scratch_.index = n;
        scratch_.received_ns = arrival_ns_;
        if (!out_->try_push(scratch_)) ++dropped_by_pipeline_;
    }

    // The stream's skeleton from the bones present and their places in their parents, as
    // local rotations in a right-handed Y-up world (opening thread, allocates).
    void adopt_humanoid(const std::array<bool, kHumanoidBoneCount>& present,
                        const std::array<Eigen::Vector3d, kHumanoidBoneCount>& local, std::string name);
    // Sizes `out` to the stream's frame and sets every node's rotation to the identity;
    // returns the first rotation (w, x, y, z per node). Any thread, no allocation.
    float* identity_rotations(stream::SkeletonFrame& out) const;

    // "vmc:HOST:PORT" (allocates): the listener; a client source names its server instead.
    virtual std::string where() const;
    // Seconds since the source was opened, for the events (any thread, no allocation).
    double seconds() const;
    // The counters every such stream has, for counters() (allocate).
    std::int64_t lost() const { return clock_ ? clock_->lost() : 0; }
    std::int64_t late() const { return clock_ ? clock_->late() : 0; }
    // Appends oversized, other_senders, clock_jumps, dropped_by_pipeline and kernel_dropped
    // (the socket's, every body's: UdpReceiver::kernel_dropped), in that order.
    void append_stream_counters(std::vector<std::pair<std::string, std::int64_t>>& out) const;

    static constexpr int kEarlyFrames = 30;
    static constexpr std::int64_t kEarlyNs = 500'000'000;

    // A frame that came before the rate was known: written on the opening thread, read
    // and cleared by run() (no allocation: reserved at the opening).
    struct Early {
        stream::SkeletonFrame frame;
        std::int64_t arrival_ns;
        double sender_time;    // NaN: the sender sent none
        std::uint32_t sample;  // the sender's frame counter (0: none)
    };

    std::string host_;  // opening thread
    SenderAddress sender_;
    UdpStreamWording wording_;
    std::unique_ptr<UdpReceiver> own_socket_;  // null in a follower
    UdpReceiver& socket_;                      // own_socket_, or the leader's
    stream::StreamSetup setup_;                // written by adopt_humanoid while waiting
    HumanoidSkeleton humanoid_;                // likewise
    bool have_skeleton_ = false;
    std::optional<FrameClock> clock_;  // set once, when the rate is known
    std::vector<Early> early_;
    SenderLock lock_;
    SourceWatch watch_;
    std::int64_t arrival_ns_ = 0;  // of the datagram being decoded
    std::int64_t oversized_ = 0;   // datagrams larger than the buffer, not decoded
    Fault last_fault_;             // the last datagram refused, for the malformed report
    FaultTally fault_tally_;       // every datagram refused, by reason
    // "; most often REASON (...): N of M" for a malformed report, empty before a fault.
    std::string fault_reasons() const;
    // wait_for_clock also waits until this many performers are followed (0: those heard
    // before the clocks are known, and, with census_, for kCensusNs after the first pose or
    // until kEarlyFrames came, whichever is first).
    int wanted_performers_ = 0;
    bool census_ = false;  // other bodies may be heard and followed (no single one asked for)
    // Bodies first heard once running are taken in (spares made when the waiting ends), with
    // or without a census (Motive's model description names those there at the start).
    bool takes_late_bodies_ = false;
    // A sender's bodies of one frame come together: a tenth of a second after the first pose
    // every body sending at 10 Hz or more has been heard, even with the rate given (?fps=).
    static constexpr std::int64_t kCensusNs = 100'000'000;
    // Datagrams' bodies no performer follows (past kMaxPerformers, or first heard once the
    // stream ran by a source that takes none late: no make_spare), counted by the derived
    // source's decoder hook.
    std::int64_t other_bodies_ = 0;

private:
    // Reads one datagram (or waits timeout_ms) and hands it to decode() if its sender is
    // the stream's (no allocation; the "connected" report allocates).
    void receive(int timeout_ms);
    // The shared reports: other_sender, clock_jump, silent (allocate only when reporting).
    void report_news();
    void report_resumed(double gap_s);
    // The clock from the early frames once they tell it (opening thread).
    void start_clock(double fps);
    bool clocks_known() const;
    // The frames that came before the clock was known, numbered and pushed (source thread).
    void deliver_early(stream::FramePort& out);

    stream::FramePort* out_ = nullptr;  // source thread, while run() runs
    stream::SkeletonFrame scratch_;
    std::vector<std::uint8_t> buffer_;  // one datagram
    std::int64_t opened_ns_ = 0;
    std::int64_t dropped_by_pipeline_ = 0;
    std::vector<std::unique_ptr<UdpSenderSource>> followers_;  // those taken in, then the spares
    // Followers taken in (at the opening, or late): written by the source thread once
    // running, read by any (a late performer's name).
    std::atomic<int> taken_in_{0};
    std::int64_t taken_in_late_ = 0;  // source thread: bodies first heard once running, taken in
    // Each performer's name, fixed by the source thread before its first frame is pushed (at
    // run's start, or when a late body is taken in, before taken_in_ is raised) and read by
    // any thread once names_latched_ is set; a longer name is cut at
    // stream::kMaxPerformerNameBytes, counted (names_cut) and said once (no allocation but
    // the saying).
    std::array<stream::PerformerName, stream::kMaxPerformers> names_{};
    std::atomic<bool> names_latched_{false};
    std::int64_t names_cut_ = 0;
    void latch_name(int performer, const UdpSenderSource& body);
    int performer_ = 0;  // this body's, in its leader's stream
    // The spares (make_spare), after the opening's followers (opening thread).
    void make_spares();
};

}  // namespace kinedex::drivers
