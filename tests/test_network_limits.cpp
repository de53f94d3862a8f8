// The network sources against a hostile network, each limit by its reproducer over
// loopback (docs/devices.md, "Limits"): a forged sender clock, a second sender on the same
// port, a flood from fresh source ports, a listener the network can reach, a drip of
// digits into the Axis decoder; and the datagram path allocating nothing once running.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <thread>

#include "kinedex/drivers/axis_decoder.hpp"
#include "kinedex/drivers/axis_source.hpp"
#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/open_source.hpp"
#include "kinedex/drivers/sender_address.hpp"
#include "kinedex/drivers/sender_lock.hpp"
#include "kinedex/drivers/vmc_decoder.hpp"
#include "kinedex/drivers/vmc_source.hpp"
#include "kinedex/sim/axis_broadcaster.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/udp_sender.hpp"
#include "kinedex/sim/vmc_performer.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using namespace std::chrono_literals;
constexpr std::int64_t kMs = 1'000'000;

std::vector<std::uint8_t> frame_bundle(const sim::VmcFramePoses& pose, double t) {
    return sim::vmc_frame_bundle(pose, t);
}

// Another performer: taller, its left arm forward.
sim::VmcFramePoses other_pose() {
    sim::VmcFramePoses f = unity_t_pose();
    for (auto& b : f.bones)
        for (float& v : b.p) v *= 1.3f;
    const float h = std::sqrt(0.5f);
    f.bones[static_cast<int>(HumanoidBone::left_upper_arm)].q = {0, h, 0, h};
    return f;
}

drivers::VmcOptions on_free_port() {
    drivers::VmcOptions o;
    o.port = 0;
    o.fps = 120;
    return o;
}

// A source running into a capture on its own thread, stopped and joined on destruction.
struct Running {
    CapturePort port;
    std::stop_source stop;
    std::jthread runner;
    explicit Running(stream::Source& source) : runner([this, &source] { source.run(port, stop.get_token()); }) {}
    ~Running() { finish(); }
    void finish() {
        stop.request_stop();
        if (runner.joinable()) runner.join();
    }
    // Waits until `count` frames came or `patience` passed.
    void wait_for(std::size_t count, std::chrono::milliseconds patience = 5s) {
        for (auto until = std::chrono::steady_clock::now() + patience;
             port.size() < count && std::chrono::steady_clock::now() < until;)
            std::this_thread::sleep_for(2ms);
    }
};

// A UDP socket bound to a loopback port of its own before it sends anywhere.
class BoundSender {
public:
    BoundSender() {
        fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
        socklen_t len = sizeof a;
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
        port_ = ntohs(a.sin_port);
    }
    ~BoundSender() { ::close(fd_); }
    BoundSender(const BoundSender&) = delete;
    BoundSender& operator=(const BoundSender&) = delete;
    int port() const { return port_; }
    void send_to(int port, const std::vector<std::uint8_t>& packet) const {
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        a.sin_port = htons(static_cast<std::uint16_t>(port));
        ::sendto(fd_, packet.data(), packet.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
    }

private:
    int fd_ = -1, port_ = 0;
};

// ---- the sender's clock ----

TEST(FrameClock, AJumpOfTheSendersClockIsANewRunNotAGapToFill) {
    drivers::FrameClock clock(120);
    std::int64_t arrival = 5000 * kMs;
    for (int i = 0; i < 100; ++i) ASSERT_EQ(clock.number(arrival += 8 * kMs, 10.0 + i / 120.0), i);
    EXPECT_EQ(clock.number(arrival += kMs, 2000.0), 100) << "a forged clock: the next number, no gap";
    EXPECT_EQ(clock.number(arrival += 7 * kMs, 10.0 + 100 / 120.0), 101) << "the real clock again";
    EXPECT_EQ(clock.number(arrival += kMs, 1e30), 102) << "a clock past any frame number";
    EXPECT_EQ(clock.number(arrival += 7 * kMs, 10.0 + 101 / 120.0), 103);
    EXPECT_EQ(clock.lost(), 0);
    EXPECT_EQ(clock.jumps(), 4) << "two forward, two back";
    // A real loss, within the bound and the time that passed, is still lost frames.
    EXPECT_EQ(clock.number(arrival += 92 * kMs, 10.0 + 112 / 120.0), 114);
    EXPECT_EQ(clock.lost(), 10);
    EXPECT_EQ(clock.jumps(), 4);
}

TEST(FrameClock, AnInfiniteOrNanSendersClockIsNoClock) {
    drivers::FrameClock clock(120);
    std::int64_t arrival = 5000 * kMs;
    for (int i = 0; i < 10; ++i) ASSERT_EQ(clock.number(arrival += 8 * kMs, 10.0 + i / 120.0), i);
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(clock.number(arrival += 8 * kMs, inf), 10) << "counted as it came";
    EXPECT_EQ(clock.number(arrival += 8 * kMs, -inf), 11);
    EXPECT_EQ(clock.number(arrival += 8 * kMs, std::numeric_limits<double>::quiet_NaN()), 12);
    EXPECT_EQ(clock.number(arrival += 8 * kMs, 10.0 + 13 / 120.0), 13) << "the sender's clock again, same run";
    EXPECT_EQ(clock.lost(), 0);
    EXPECT_EQ(clock.late(), 0);
    EXPECT_EQ(clock.jumps(), 0) << "no clock is no jump";
}

TEST(FrameClock, JumpsWithinTheBoundFillNoMoreThanTheTimeThatPassed) {
    // 0.9 s of the sender's clock every millisecond, for a second: each jump is within
    // kMaxJumpS, but all told they would fill 15 minutes.
    drivers::FrameClock clock(120);
    std::int64_t arrival = 0;
    double t = 0;
    clock.number(arrival, t);
    std::int64_t last = 0;
    for (int i = 0; i < 1000; ++i) last = std::max(last, clock.number(arrival += kMs, t += 0.9));
    const double bound = drivers::FrameClock::kMaxJumpS * 120;
    EXPECT_LE(clock.lost(), 1.0 * 120 + bound) << "the second that passed, and the bound";
    EXPECT_LE(last, 1000 + 1.0 * 120 + bound);
    EXPECT_GE(clock.jumps(), 990);
}

// The reproducer: one bundle (the clock at `forged`, and the hips) from the sender's own
// address amid a 120 Hz stream (issue 33, finding 3): one frame more, not a gap to fill.
TEST(VmcSource, ASendersForgedClockAddsOneFrameNotThousands) {
    for (float forged : {2000.0f, 1e7f}) {
        drivers::VmcSource source(on_free_port());
        EventLog log;
        log.attach(source);
        sim::UdpSender sender("127.0.0.1", source.port());
        const sim::VmcFramePoses pose = unity_t_pose();
        sender.send(frame_bundle(pose, 10));
        source.wait_for_sender({});
        Running run(source);
        for (int i = 1; i < 240; ++i) {
            if (i == 120)
                sender.send(osc_bundle({osc_message("/VMC/Ext/T", {forged}),
                                        vmc_bone("Hips", pose.bones[static_cast<int>(HumanoidBone::hips)])}));
            sender.send(frame_bundle(pose, 10 + i / 120.0));
            std::this_thread::sleep_for(1ms);
        }
        run.wait_for(241);
        std::this_thread::sleep_for(50ms);
        run.finish();
        const auto frames = run.port.frames();
        ASSERT_EQ(frames.size(), 241u) << forged << ": 240 frames and the forged one";
        for (std::size_t i = 0; i < frames.size(); ++i) ASSERT_EQ(frames[i].index, static_cast<std::int64_t>(i));
        EXPECT_EQ(counter(source, "lost"), 0);
        EXPECT_EQ(counter(source, "clock_jumps"), 2) << "ahead, and back";
        EXPECT_GE(log.count("clock_jump"), 1);
        EXPECT_LE(log.count("clock_jump"), 2) << "at most one a second";
    }
}

// ---- one sender per stream ----

// The first sender's stream with a second sender's datagrams interleaved, its own clock far
// from the first's: before the lock, 1,433,400 frames counted lost and the squat missed.
void interleave_two_senders(sim::UdpSender& first, sim::UdpSender& second, Running& run) {
    const sim::VmcFramePoses a = unity_t_pose(), b = other_pose();
    for (int i = 1; i <= 120; ++i) {
        first.send(frame_bundle(a, 10 + i / 120.0));
        second.send(frame_bundle(b, 500 + i / 120.0));
        std::this_thread::sleep_for(1ms);
    }
    run.wait_for(121);
    std::this_thread::sleep_for(50ms);
    const auto frames = run.port.frames();
    ASSERT_EQ(frames.size(), 121u);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        ASSERT_EQ(frames[i].index, static_cast<std::int64_t>(i));
        ASSERT_EQ(frames[i].channels, frames[0].channels) << "frame " << i << " is the first sender's pose";
    }
}

// The counters are the summary's, read once run() has returned (as the pipeline reads
// them): the source thread writes them unsynchronised while it runs.
TEST(VmcSource, ASecondSenderIsCountedNotMixedIn) {
    drivers::VmcSource source(on_free_port());
    EventLog log;
    log.attach(source);
    sim::UdpSender first("127.0.0.1", source.port()), second("127.0.0.1", source.port());
    first.send(frame_bundle(unity_t_pose(), 10));
    source.wait_for_sender({});
    Running run(source);
    interleave_two_senders(first, second, run);
    run.finish();
    EXPECT_EQ(counter(source, "other_senders"), 120);
    EXPECT_EQ(counter(source, "lost"), 0);
    EXPECT_EQ(counter(source, "clock_jumps"), 0);
    EXPECT_NE(log.detail_of("other_sender").find(":" + std::to_string(second.local_port())), std::string::npos)
        << log.detail_of("other_sender");
}

TEST(VmcSource, ASecondSenderTakesOverOnlyAfterSilence) {
    drivers::VmcSource source(on_free_port());
    EventLog log;
    log.attach(source);
    sim::UdpSender first("127.0.0.1", source.port()), second("127.0.0.1", source.port());
    const sim::VmcFramePoses a = unity_t_pose(), b = other_pose();
    first.send(frame_bundle(a, 10));
    source.wait_for_sender({});
    Running run(source);
    interleave_two_senders(first, second, run);
    // The first falls silent; the second is heard once the first has been silent for
    // kReleaseNs, its frames numbered on from the first's.
    const auto handover = std::chrono::steady_clock::now() + std::chrono::nanoseconds(drivers::SenderLock::kReleaseNs);
    for (int i = 121; std::chrono::steady_clock::now() < handover + 300ms; ++i) {
        second.send(frame_bundle(b, 500 + i / 120.0));
        std::this_thread::sleep_for(10ms);
    }
    run.finish();
    const auto frames = run.port.frames();
    ASSERT_GT(frames.size(), 122u);
    EXPECT_EQ(frames[121].index, 121) << "the new sender goes on from the next number";
    EXPECT_NE(frames.back().channels, frames[0].channels) << "the second sender's pose";
    EXPECT_EQ(counter(source, "lost"), 0);
    EXPECT_EQ(log.count("connected"), 2);
    EXPECT_NE(log.detail_of("connected").find("was silent"), std::string::npos) << log.detail_of("connected");
    const std::vector<std::string> kinds = log.kinds();
    EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "silent"), 1);
}

TEST(VmcSource, AFloodFromFreshSourcePortsMakesAFewEventsAndNoFrames) {
    drivers::VmcSource source(on_free_port());
    EventLog log;
    log.attach(source);
    sim::UdpSender sender("127.0.0.1", source.port());
    const sim::VmcFramePoses a = unity_t_pose();
    sender.send(frame_bundle(a, 10));
    source.wait_for_sender({});
    Running run(source);
    // Before the lock, 5,000 packets from fresh source ports made 5,037 events.
    const auto flood = frame_bundle(other_pose(), 0);
    const auto start = std::chrono::steady_clock::now();
    constexpr int kFlood = 5000;
    int frames_sent = 1;
    for (int i = 0; i < kFlood; ++i) {
        sim::UdpSender fresh("127.0.0.1", source.port());
        fresh.send(flood);
        if (i % 50 == 0) sender.send(frame_bundle(a, 10 + frames_sent++ / 120.0));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    run.wait_for(static_cast<std::size_t>(frames_sent));
    std::this_thread::sleep_for(100ms);
    run.finish();
    const auto frames = run.port.frames();
    // The kernel may drop any datagram of the burst, the sender's frames among them (seen on
    // a loaded machine): each frame missing is one it dropped, and counted.
    EXPECT_LE(frames.size(), static_cast<std::size_t>(frames_sent));
    EXPECT_GE(static_cast<std::int64_t>(frames.size()) + counter(source, "kernel_dropped"), frames_sent);
    EXPECT_GE(frames.size(), static_cast<std::size_t>(frames_sent) * 9 / 10);
    for (const auto& f : frames) ASSERT_EQ(f.channels, frames[0].channels) << "only the first sender's pose";
    // UDP may drop some of a flood; none is decoded, each is counted.
    EXPECT_LE(counter(source, "other_senders"), kFlood);
    EXPECT_GE(counter(source, "other_senders"), kFlood * 9 / 10);
    EXPECT_EQ(log.count("connected"), 1);
    EXPECT_GE(log.count("other_sender"), 1);
    EXPECT_LE(log.count("other_sender"), 2 + static_cast<int>(seconds)) << "at most one a second";
    EXPECT_LE(log.events.size(), 4u + static_cast<std::size_t>(seconds));
}

std::string refusal_of(const std::string& vmc_uri) {
    try {
        drivers::parse_vmc_uri(vmc_uri);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "accepted";
}

TEST(VmcSource, ASenderNamedInTheUriIsTheOnlyOneEverHeard) {
    EXPECT_EQ(drivers::parse_vmc_uri("39539?sender=127.0.0.1:5000").sender.text(), "127.0.0.1:5000");
    EXPECT_EQ(drivers::parse_vmc_uri("39539?sender=192.168.1.20").sender.text(), "192.168.1.20");
    EXPECT_EQ(drivers::parse_vmc_uri("39539?sender=[::1]:7").sender.text(), "[::1]:7");
    EXPECT_EQ(drivers::parse_vmc_uri("39539?sender=::ffff:10.0.0.2").sender.text(), "10.0.0.2");
    EXPECT_EQ(refusal_of("39539?sender=tracker.local"),
              "vmc: option sender 'tracker.local': 'tracker.local' is not a numeric IPv4 or IPv6 address");
    EXPECT_EQ(refusal_of("39539?sender=127.0.0.1:0"), "vmc: option sender '127.0.0.1:0': '0' is not a port (1-65535)");

    // The named sender's port is known before the source is made: its socket is bound first.
    BoundSender named;
    drivers::VmcOptions o = on_free_port();
    o.sender = drivers::parse_sender_address("127.0.0.1:" + std::to_string(named.port()), "test");
    drivers::VmcSource source(o);
    sim::UdpSender to_stranger("127.0.0.1", source.port());
    EventLog log;
    log.attach(source);
    const sim::VmcFramePoses a = unity_t_pose(), b = other_pose();
    for (int i = 0; i < 3; ++i) to_stranger.send(frame_bundle(b, i / 120.0));  // first, yet not the stream's
    named.send_to(source.port(), frame_bundle(a, 10));
    source.wait_for_sender({});
    Running run(source);
    // The named sender falls silent for longer than the lock's release: a stranger still
    // is not heard.
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::nanoseconds(drivers::SenderLock::kReleaseNs) + 300ms;
    int sent = 3;
    for (; std::chrono::steady_clock::now() < until; ++sent) {
        to_stranger.send(frame_bundle(b, sent / 120.0));
        std::this_thread::sleep_for(10ms);
    }
    run.finish();
    const auto frames = run.port.frames();
    ASSERT_EQ(frames.size(), 1u) << "the named sender's one frame";
    // Every datagram of the stranger refused and counted (as many as a loaded machine sent).
    EXPECT_EQ(counter(source, "other_senders"), sent);
    EXPECT_EQ(log.count("connected"), 1);
}

// ---- a listener the network can reach ----

TEST(NetworkSource, AListenerTheNetworkCanReachWarnsInOneLine) {
    for (const char* host : {"127.0.0.1", "127.0.0.2", "localhost", "::1"})
        EXPECT_EQ(drivers::exposure_warning("vmc", host, 39539, {}), "") << host;
    const std::string open = drivers::exposure_warning("vmc:0.0.0.0:39539", "0.0.0.0", 39539, {});
    EXPECT_EQ(open,
              "vmc:0.0.0.0:39539 listens beyond this computer: anyone on the network can send poses to UDP port 39539 "
              "that fire the triggers, and can become the stream's sender while yours is silent (add ?sender=ADDRESS "
              "to take only your tracker's)");
    const std::string pinned = drivers::exposure_warning("vmc:0.0.0.0:39539", "0.0.0.0", 39539,
                                                         drivers::parse_sender_address("192.168.1.20", "test"));
    EXPECT_NE(pinned.find("only from 192.168.1.20"), std::string::npos) << pinned;
    EXPECT_NE(pinned.find("forges"), std::string::npos) << pinned;

    // From open_source, before the wait for a sender (here stopped at once).
    std::vector<std::string> warnings;
    drivers::SourceOptions options;
    options.warn = [&warnings](const std::string& w) { warnings.push_back(w); };
    std::stop_source stop;
    stop.request_stop();
    options.stop = stop.get_token();
    EXPECT_THROW(drivers::open_source("vmc:127.0.0.1:0", options), Error);
    EXPECT_TRUE(warnings.empty());
    EXPECT_THROW(drivers::open_source("vmc:0.0.0.0:0", options), Error);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0].find('\n'), std::string::npos);
    EXPECT_TRUE(warnings[0].starts_with("vmc:0.0.0.0:")) << warnings[0];

    // Axis over UDP the same; over TCP it is a client, no listener.
    drivers::AxisOptions axis;
    axis.udp = true;
    axis.host = "0.0.0.0";
    axis.port = 0;
    axis.skeleton = sim::make_session(sim::spec_for_duration(sim::all_actions(), 1, 3)).motion;
    const drivers::AxisSource lan(axis, {});
    EXPECT_NE(lan.warning().find("anyone on the network can send frames"), std::string::npos) << lan.warning();
    axis.host = "127.0.0.1";
    const drivers::AxisSource loopback(axis, {});
    EXPECT_EQ(loopback.warning(), "");
}

// ---- Axis ----

struct AxisFrames final : drivers::AxisDecoder::Listener {
    int width = 0, count = 0;
    std::vector<float> last;
    std::vector<std::int64_t> sequences;
    void frame(const float* c, std::int64_t sequence) override {
        ++count;
        last.assign(c, c + width);
        if (sequences.size() < sequences.capacity()) sequences.push_back(sequence);
    }
};

Motion axis_motion() {
    return sim::make_session(sim::spec_for_duration(sim::all_actions(), 2, 31)).motion;
}

TEST(AxisDecoder, ADripOfDigitsWithoutAFrameEndIsGarbageInBoundedPieces) {
    const Motion m = axis_motion();
    AxisFrames got;
    got.width = m.skeleton.channel_count;
    drivers::AxisDecoder decoder(m.skeleton, {}, got);
    // A megabyte of digits, a byte at a time. Searched from the start for every byte (as
    // before the limit), this pinned a core for hours; that it returns is the check.
    constexpr std::size_t kDrip = 1 << 20;
    const std::uint8_t digit = '7';
    for (std::size_t i = 0; i < kDrip; ++i) decoder.feed({&digit, 1});
    constexpr std::size_t kPiece = drivers::AxisDecoder::kMaxStringFrame + 1;
    EXPECT_EQ(decoder.counters().garbage_bytes, static_cast<std::int64_t>(kDrip / kPiece * kPiece))
        << "given up every kMaxStringFrame bytes: never more is held";
    // What is held runs into the next frame (a string frame has no start mark): that one is
    // garbage too, and the frame after it is read.
    const auto frame = sim::axis_frame_packet(m, 5, 0, sim::AxisFormat::string);
    const std::uint8_t newline = '\n';
    decoder.feed({&newline, 1});
    decoder.feed(frame);
    decoder.feed(frame);
    EXPECT_EQ(got.count, 1);
    const std::string_view text(reinterpret_cast<const char*>(frame.data()), frame.size());
    EXPECT_EQ(decoder.counters().garbage_bytes, static_cast<std::int64_t>(kDrip + 1 + text.find("||") + 2))
        << "the white space after a frame's end is not garbage";
    ASSERT_EQ(got.last.size(), static_cast<std::size_t>(m.skeleton.channel_count));
    for (int c = 0; c < m.skeleton.channel_count; ++c) ASSERT_NEAR(got.last[c], m.frame(5)[c], 2e-4f) << c;
}

TEST(AxisDecoder, AFrameThatCannotBeReadIsSkippedWholeNotByteByByte) {
    const Motion m = axis_motion();
    AxisFrames got;
    got.width = m.skeleton.channel_count;
    drivers::AxisDecoder decoder(m.skeleton, {}, got);
    // An index past an int: read again from each next byte, 60,000 digits cost 1.8e9 reads.
    std::string text(60000, '9');
    text += " Avatar 1 2 3 ||";
    decoder.feed({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
    decoder.feed(sim::axis_frame_packet(m, 2, 0, sim::AxisFormat::string));
    EXPECT_EQ(decoder.counters().garbage_bytes, static_cast<std::int64_t>(text.size()));
    EXPECT_EQ(got.count, 1);
}

TEST(AxisSource, AServerDrippingDigitsIsCountedAndTheNextFrameRead) {
    // The reproducer over TCP: digits without a frame end pinned a core at 88-99 %.
    const Motion m = axis_motion();
    const int server = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ASSERT_EQ(::listen(server, 1), 0);
    socklen_t len = sizeof addr;
    ::getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
    constexpr std::size_t kDigits = 300000;
    std::jthread peer([&](std::stop_token stop) {
        const int client = ::accept(server, nullptr, nullptr);
        const std::string digits(4096, '7');
        for (std::size_t sent = 0; sent < kDigits; sent += digits.size()) {
            // The first 4,096 a byte at a time, then in pieces.
            if (sent == 0)
                for (std::size_t i = 0; i < digits.size(); ++i) ::send(client, digits.data(), 1, MSG_NOSIGNAL);
            else
                ::send(client, digits.data(), digits.size(), MSG_NOSIGNAL);
        }
        std::vector<std::uint8_t> frames = {'\n'};
        for (int i = 0; i < 2; ++i) {
            const auto f = sim::axis_frame_packet(m, 3, 0, sim::AxisFormat::string);
            frames.insert(frames.end(), f.begin(), f.end());
        }
        ::send(client, frames.data(), frames.size(), MSG_NOSIGNAL);
        while (!stop.stop_requested()) std::this_thread::sleep_for(10ms);
        ::close(client);
    });
    drivers::AxisOptions o;
    o.port = ntohs(addr.sin_port);
    o.skeleton = m;
    drivers::AxisSource source(o, {});
    const auto frames = capture(source, 2, 2s);
    // Whether digits are still held when the newline comes depends on how TCP cut the stream:
    // given up at the last piece, nothing runs into the first frame and both are read.
    ASSERT_GE(frames.size(), 1u) << "the frame after the drip";
    EXPECT_LE(frames.size(), 2u) << "two frames were sent";
    EXPECT_GE(counter(source, "garbage_bytes"), static_cast<std::int64_t>(kDigits));
    peer.request_stop();
    peer.join();
    ::close(server);
}

TEST(AxisSource, OverUdpASecondSenderAndAForgedSequenceAreBounded) {
    const Motion m = axis_motion();
    drivers::AxisOptions o;
    o.udp = true;
    o.port = 0;
    o.skeleton = m;
    o.fps = 120;
    drivers::AxisSource source(o, {});
    EventLog log;
    log.attach(source);
    Running run(source);
    sim::UdpSender first("127.0.0.1", source.port()), second("127.0.0.1", source.port());
    for (int i = 0; i < 60; ++i) {
        if (i == 30)  // from the first's own address: a sequence 4e9 frames on
            first.send(sim::axis_frame_packet(m, i, 4'000'000'000u, sim::AxisFormat::binary));
        first.send(sim::axis_frame_packet(m, i, static_cast<std::uint32_t>(i), sim::AxisFormat::binary));
        second.send(sim::axis_frame_packet(m, m.frames - 1 - i, 1'000'000u + i, sim::AxisFormat::binary));
        std::this_thread::sleep_for(1ms);
    }
    run.wait_for(61);
    std::this_thread::sleep_for(50ms);
    run.finish();
    const auto frames = run.port.frames();
    ASSERT_EQ(frames.size(), 61u);
    for (std::size_t i = 0; i < frames.size(); ++i) ASSERT_EQ(frames[i].index, static_cast<std::int64_t>(i));
    EXPECT_EQ(counter(source, "other_senders"), 60);
    EXPECT_EQ(counter(source, "clock_jumps"), 2);
    EXPECT_EQ(counter(source, "lost"), 0);
    EXPECT_EQ(log.count("connected"), 1);
    EXPECT_EQ(log.count("other_sender"), 1);
}

// ---- the datagram path allocates nothing once running ----

TEST(VmcSource, ReceivingLockingDecodingAndNumberingAllocateNothing) {
    drivers::VmcSource source(on_free_port());
    sim::UdpSender sender("127.0.0.1", source.port());
    const sim::VmcFramePoses a = unity_t_pose();
    std::vector<std::vector<std::uint8_t>> bundles;
    for (int i = 0; i < 301; ++i) bundles.push_back(frame_bundle(a, 10 + i / 120.0));
    sender.send(bundles[0]);
    source.wait_for_sender({});
    const RunAllocations run =
        allocations_while_running(source, bundles.size(), [&](std::size_t i) { sender.send(bundles[i]); });
    EXPECT_EQ(run.frames, 301);
    EXPECT_EQ(run.allocations, 0u) << "heap allocations while 300 datagrams were received and decoded";
}

TEST(AxisDecoder, DecodingAStreamInPiecesAllocatesNothing) {
    const Motion m = axis_motion();
    AxisFrames got;
    got.width = m.skeleton.channel_count;
    got.last.reserve(static_cast<std::size_t>(got.width));
    drivers::AxisDecoder decoder(m.skeleton, {}, got);
    std::vector<std::uint8_t> stream;
    for (int i = 0; i < 40; ++i) {
        const auto p = sim::axis_frame_packet(m, i, static_cast<std::uint32_t>(i),
                                              i % 2 ? sim::AxisFormat::binary : sim::AxisFormat::string);
        stream.insert(stream.end(), p.begin(), p.end());
    }
    decoder.feed(stream);  // the first pass may size what it keeps
    const std::uint64_t before = allocations();
    for (std::size_t at = 0; at < stream.size(); at += 7)
        decoder.feed({stream.data() + at, std::min<std::size_t>(7, stream.size() - at)});
    EXPECT_EQ(allocations() - before, 0u);
    EXPECT_EQ(got.count, 80);
}

}  // namespace
}  // namespace kinedex::test
