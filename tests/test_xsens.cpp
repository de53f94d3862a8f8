// Xsens MVN's network streamer: the decoder against datagrams written byte by byte from
// the protocol specification (header, segment record, split poses, characters), faults
// counted and survived (truncation, reordering, drops, other senders), the sim sender's
// axes, and the datagram path allocating nothing once running.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/xsens_decoder.hpp"
#include "kinedex/drivers/xsens_source.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/udp_sender.hpp"
#include "kinedex/sim/xsens_performer.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;

// ---- datagrams written by hand, after the specification's tables ----

void be32(Bytes& out, std::uint32_t v) {
    out.push_back(static_cast<std::uint8_t>(v >> 24));
    out.push_back(static_cast<std::uint8_t>(v >> 16));
    out.push_back(static_cast<std::uint8_t>(v >> 8));
    out.push_back(static_cast<std::uint8_t>(v));
}
void bef(Bytes& out, float f) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, 4);
    be32(out, u);
}

struct Segment {
    std::int32_t id;
    float x, y, z, re, i, j, k;
};
// A segment at (id/10, 2·id/10, 3·id/10) m turned by id·0.05 rad about Z.
Segment segment(int id) {
    const float a = 0.025f * static_cast<float>(id);
    return {id, 0.1f * id, 0.2f * id, 0.3f * id, std::cos(a), 0, 0, std::sin(a)};
}

// Header: "MXTP" + type, sample counter, datagram counter, item count, time code,
// character id, body segments, props, finger segments, 2 reserved, payload size.
Bytes datagram(const char* type, std::uint32_t sample, std::uint8_t counter, std::uint32_t time_ms,
               std::uint8_t character, const std::vector<Segment>& items, int payload = -1) {
    Bytes d(type, type + 6);
    be32(d, sample);
    d.push_back(counter);
    d.push_back(static_cast<std::uint8_t>(items.size()));
    be32(d, time_ms);
    d.push_back(character);
    d.push_back(23);
    d.push_back(0);
    d.push_back(0);
    d.push_back(0);
    d.push_back(0);
    const int size = payload >= 0 ? payload : static_cast<int>(items.size()) * 32;
    d.push_back(static_cast<std::uint8_t>(size >> 8));
    d.push_back(static_cast<std::uint8_t>(size));
    for (const Segment& s : items) {
        be32(d, static_cast<std::uint32_t>(s.id));
        for (float v : {s.x, s.y, s.z, s.re, s.i, s.j, s.k}) bef(d, v);
    }
    return d;
}
std::vector<Segment> segments(int from, int to) {  // ids from..to
    std::vector<Segment> out;
    for (int id = from; id <= to; ++id) out.push_back(segment(id));
    return out;
}
Bytes whole_pose(std::uint32_t sample, std::uint8_t character = 0) {
    return datagram("MXTP02", sample, 0x80, 1000 + 8 * sample, character, segments(1, 23));
}

struct Poses final : drivers::XsensDecoder::Listener {
    std::vector<drivers::MvnPose> got;
    void pose(const drivers::MvnPose& p) override { got.push_back(p); }
};

// Whether the datagram was taken (or read past): no fault.
bool feed(drivers::XsensDecoder& d, const Bytes& b) {
    return !d.feed(b).failed();
}

TEST(XsensDecoder, TheHeaderAndSegmentRecordAreReadAsTheSpecificationLaysThemOut) {
    Poses poses;
    drivers::XsensDecoder d(poses);
    ASSERT_TRUE(feed(d, datagram("MXTP02", 0x01020304, 0x80, 0x0A0B0C0D, 3, segments(1, 23))));
    ASSERT_EQ(poses.got.size(), 1u);
    const drivers::MvnPose& p = poses.got[0];
    EXPECT_EQ(p.sample, 0x01020304u);   // big-endian
    EXPECT_EQ(p.time_ms, 0x0A0B0C0Du);  // ms since the recording began
    EXPECT_EQ(p.character, 3);
    EXPECT_EQ(d.character(), 3);  // the first heard
    for (int id = 1; id <= 23; ++id) {
        const Segment s = segment(id);
        const auto& got = p.segments[static_cast<std::size_t>(id - 1)];  // id = index + 1
        EXPECT_FLOAT_EQ(got.p[0], s.x);
        EXPECT_FLOAT_EQ(got.p[2], s.z);
        EXPECT_NEAR(got.q[0], s.re, 1e-6);  // re first, then i, j, k
        EXPECT_NEAR(got.q[3], s.k, 1e-6);
    }
    EXPECT_STREQ(drivers::kMvnSegmentNames[0], "Pelvis");
    EXPECT_STREQ(drivers::kMvnSegmentNames[22], "Left Toe");
}

TEST(XsensDecoder, APoseSplitOverDatagramsIsOnePoseInAnyOrder) {
    for (bool reversed : {false, true}) {
        Poses poses;
        drivers::XsensDecoder d(poses);
        std::vector<Bytes> parts = {datagram("MXTP02", 7, 0x00, 50, 0, segments(1, 10)),
                                    datagram("MXTP02", 7, 0x01, 50, 0, segments(11, 20)),
                                    datagram("MXTP02", 7, 0x82, 50, 0, segments(21, 23))};
        if (reversed) std::swap(parts[0], parts[2]);
        for (const Bytes& b : parts) EXPECT_TRUE(feed(d, b));
        ASSERT_EQ(poses.got.size(), 1u) << reversed;
        EXPECT_FLOAT_EQ(poses.got[0].segments[15].p[1], segment(16).y);
        EXPECT_EQ(d.counters().incomplete_poses, 0);
    }
}

TEST(XsensDecoder, APoseMissingADatagramIsCountedAndTheNextIsWhole) {
    Poses poses;
    drivers::XsensDecoder d(poses);
    feed(d, datagram("MXTP02", 1, 0x00, 0, 0, segments(1, 12)));  // its second half lost
    feed(d, whole_pose(2));
    EXPECT_EQ(poses.got.size(), 1u);
    EXPECT_EQ(poses.got[0].sample, 2u);
    EXPECT_EQ(d.counters().incomplete_poses, 1);
    // Every datagram of a pose came, flagged last, and the body is not whole: a sender short of segments.
    feed(d, datagram("MXTP02", 3, 0x80, 0, 0, segments(1, 22)));
    EXPECT_EQ(d.counters().incomplete_poses, 2);
}

TEST(XsensDecoder, TruncatedAndMissizedDatagramsAreRefusedWithTheirOffset) {
    Poses poses;
    drivers::XsensDecoder d(poses);
    Bytes cut = whole_pose(1);
    cut.resize(cut.size() - 5);
    Fault fault;
    EXPECT_TRUE((fault = d.feed(cut)).failed());
    EXPECT_EQ(d.counters().truncated, 1);
    Bytes header_only = whole_pose(1);
    header_only.resize(20);
    EXPECT_TRUE((fault = d.feed(header_only)).failed());
    EXPECT_EQ(d.counters().truncated, 2);
    Bytes longer = whole_pose(1);
    longer.push_back(0);
    EXPECT_TRUE((fault = d.feed(longer)).failed());
    EXPECT_EQ(d.counters().wrong_sizes, 1);
    EXPECT_EQ(fault.offset(), 22u);  // the payload size disagrees
    EXPECT_STREQ(fault.reason(), "longer than its items or payload size say");
    EXPECT_FALSE(feed(d, datagram("MXTP02", 1, 0x80, 0, 0, segments(1, 23), 700)));
    EXPECT_EQ(d.counters().truncated + d.counters().wrong_sizes, 4);
    // Before MVN 2019 the payload size was reserved (0): the item count is enough.
    EXPECT_TRUE(feed(d, datagram("MXTP02", 2, 0x80, 0, 0, segments(1, 23), 0)));
    EXPECT_EQ(poses.got.size(), 1u);
    EXPECT_FALSE(feed(d, Bytes{'O', 'S', 'C', '!', '0', '2'}));
    EXPECT_EQ(d.counters().not_mxtp, 1);
}

TEST(XsensDecoder, BadValuesAreRefusedWholeAndNamedByOffset) {
    Poses poses;
    drivers::XsensDecoder d(poses);
    auto with = [](int index, Segment s) {
        auto items = segments(1, 23);
        items[static_cast<std::size_t>(index)] = s;
        return datagram("MXTP02", 1, 0x80, 0, 0, items);
    };
    Fault fault;
    EXPECT_TRUE((fault = d.feed(with(4, {5, NAN, 0, 0, 1, 0, 0, 0}))).failed());
    EXPECT_EQ(fault.offset(), 24u + 4 * 32 + 4);
    EXPECT_STREQ(fault.reason(), "a value not finite or huge");
    EXPECT_TRUE((fault = d.feed(with(4, {5, 0, 0, 0, 0.5f, 0, 0, 0}))).failed());  // not a rotation
    EXPECT_TRUE((fault = d.feed(with(4, {0, 0, 0, 0, 1, 0, 0, 0}))).failed());     // no segment 0
    EXPECT_TRUE((fault = d.feed(with(4, {5, 0, 0, 1e9f, 1, 0, 0, 0}))).failed());
    EXPECT_EQ(d.counters().bad_values, 4);
    EXPECT_TRUE(poses.got.empty());
    // Props and finger segments after the body are read past.
    auto items = segments(1, 23);
    items.push_back(segment(24));
    EXPECT_TRUE(feed(d, datagram("MXTP02", 2, 0x80, 0, 0, items)));
    EXPECT_EQ(poses.got.size(), 1u);
}

TEST(XsensDecoder, LateAndRepeatedPosesAreCountedNotDelivered) {
    Poses poses;
    drivers::XsensDecoder d(poses);
    feed(d, whole_pose(10));
    feed(d, whole_pose(12));
    feed(d, whole_pose(11));  // reordered: older than the last delivered
    feed(d, whole_pose(12));  // repeated
    feed(d, whole_pose(13));
    ASSERT_EQ(poses.got.size(), 3u);
    EXPECT_EQ(poses.got[2].sample, 13u);
    EXPECT_EQ(d.counters().late, 1);
    // The sample counter wraps at 32 bits.
    Poses wrapped;
    drivers::XsensDecoder w(wrapped);
    feed(w, whole_pose(0xFFFFFFFFu));
    feed(w, whole_pose(0));
    feed(w, whole_pose(0xFFFFFFFFu));
    EXPECT_EQ(wrapped.got.size(), 2u);
    EXPECT_EQ(w.counters().late, 1);
}

TEST(XsensDecoder, ASenderRestartingItsCountersIsANewRunNotLatePoses) {
    // MVN restarted on the same address and port: the sample counter and time code begin
    // again from 0, over a thousand samples and eight seconds behind.
    Poses poses;
    drivers::XsensDecoder d(poses);
    for (std::uint32_t s = 1000; s < 1010; ++s) feed(d, whole_pose(s));
    for (std::uint32_t s = 0; s < 5; ++s) feed(d, whole_pose(s));
    ASSERT_EQ(poses.got.size(), 15u);
    EXPECT_EQ(poses.got.back().sample, 4u);
    EXPECT_EQ(d.counters().late, 0);
    EXPECT_EQ(d.counters().sender_restarts, 1);
    // The time code alone going back past the bound (the sample counter by fewer than
    // kMaxLateSamples) is a restart too; a step back within both bounds is a late pose.
    const auto back_ms = static_cast<std::uint32_t>(drivers::FrameClock::kMaxJumpS * 1000) + 500;
    const std::uint32_t t = 1000 + 8 * 4;
    feed(d, datagram("MXTP02", 2, 0x80, t - 8, 0, segments(1, 23)));
    EXPECT_EQ(d.counters().late, 1);
    feed(d, datagram("MXTP02", 3, 0x80, t - back_ms, 0, segments(1, 23)));
    ASSERT_EQ(poses.got.size(), 16u);
    EXPECT_EQ(poses.got.back().sample, 3u);
    EXPECT_EQ(d.counters().sender_restarts, 2);
    EXPECT_EQ(d.counters().late, 1);
}

TEST(XsensDecoder, ANewSenderIsFollowedInItsOwnCharacterUnlessOneWasAskedFor) {
    Poses poses, asked;
    drivers::XsensDecoder any(poses), one(asked, 0);
    for (std::uint32_t s = 0; s < 3; ++s) {
        feed(any, whole_pose(s, 0));
        feed(one, whole_pose(s, 0));
    }
    any.restart();
    one.restart();
    for (std::uint32_t s = 0; s < 3; ++s) {
        feed(any, whole_pose(s, 5));
        feed(one, whole_pose(s, 5));
    }
    EXPECT_EQ(any.character(), 5) << "the first heard of the new sender";
    ASSERT_EQ(poses.got.size(), 6u);
    EXPECT_EQ(poses.got.back().character, 5);
    EXPECT_EQ(any.counters().other_characters, 0);
    EXPECT_EQ(one.character(), 0) << "the one asked for stays";
    EXPECT_EQ(asked.got.size(), 3u);
    EXPECT_EQ(one.counters().other_characters, 3);
}

TEST(XsensDecoder, CharactersSharingThePortAreToldApart) {
    Poses first, second;
    drivers::XsensDecoder any(first), one(second, 1);
    for (std::uint32_t s = 0; s < 4; ++s)
        for (std::uint8_t c : {std::uint8_t{0}, std::uint8_t{1}}) {
            feed(any, whole_pose(s, c));
            feed(one, whole_pose(s, c));
        }
    EXPECT_EQ(any.character(), 0);
    ASSERT_EQ(first.got.size(), 4u);
    ASSERT_EQ(second.got.size(), 4u);
    for (const auto& p : second.got) EXPECT_EQ(p.character, 1);
    EXPECT_EQ(any.counters().other_characters, 4);
    // Meta data (12), scale (13), time code (25): read past, not faults.
    EXPECT_TRUE(feed(any, datagram("MXTP12", 0, 0x80, 0, 0, {})));
    EXPECT_TRUE(feed(any, datagram("MXTP13", 0, 0x80, 0, 0, {})));
    EXPECT_EQ(any.counters().other_types, 2);
}

TEST(XsensDecoder, TheSimSendersDatagramsReadBackExactly) {
    sim::MvnFramePose pose;
    for (int s = 0; s < sim::kMvnSegments; ++s) {
        pose.p[s] = {0.01f * s, -0.02f * s, 1.0f + 0.03f * s};
        const float a = 0.1f * s;
        pose.q[s] = {std::cos(a), std::sin(a), 0, 0};
    }
    for (int split : {23, 10, 1}) {
        Poses poses;
        drivers::XsensDecoder d(poses);
        const auto datagrams = sim::mvn_pose_datagrams(pose, 5, 40, 2, split);
        EXPECT_EQ(datagrams.size(), static_cast<std::size_t>((23 + split - 1) / split));
        EXPECT_EQ(datagrams.back()[10] & 0x80, 0x80);  // the last flagged
        if (split == 23) {
            EXPECT_EQ(datagrams[0].size(), 24u + 23 * 32);
        }
        for (const auto& b : datagrams) EXPECT_TRUE(feed(d, b));
        ASSERT_EQ(poses.got.size(), 1u);
        for (int s = 0; s < sim::kMvnSegments; ++s) {
            EXPECT_FLOAT_EQ(poses.got[0].segments[s].p[2], pose.p[s][2]);
            EXPECT_NEAR(poses.got[0].segments[s].q[1], pose.q[s][1], 1e-6);
        }
    }
}

// ---- the sim sender's world: Z up, X forward, right-handed, metres ----

sim::XsensPerformer performer_of(const Motion& m) {
    const RigMap rig = map_rig(m.skeleton, m.path);
    return sim::XsensPerformer(sim::VmcPerformer(m, rig, is_z_up(m, rig, UpAxis::automatic)));
}
Motion sim_motion(double seconds, std::uint64_t seed) {
    return sim::make_session(sim::spec_for_duration({sim::Action::idle}, seconds, seed)).motion;
}

TEST(XsensPerformer, SendsMvnsWorldZUpRightHandedInMetres) {
    const sim::XsensPerformer perf = performer_of(sim_motion(1, 5));
    const sim::MvnFramePose& f = perf.frame(0);
    auto at = [&f](drivers::MvnSegment s) { return f.p[static_cast<std::size_t>(s)]; };
    using S = drivers::MvnSegment;
    EXPECT_GT(at(S::head)[2], at(S::pelvis)[2] + 0.4f);  // up is +Z
    EXPECT_GT(at(S::pelvis)[2], at(S::left_foot)[2] + 0.6f);
    EXPECT_LT(at(S::pelvis)[2], 2.0f);  // metres
    // Right-handed: forward (heel to toe) crossed with left (right hip to left hip) is up,
    // as MVN's X (forward) by Y (left) is Z.
    const auto fwd = [&] {
        auto v = at(S::left_toe);
        for (int a = 0; a < 3; ++a) v[a] -= at(S::left_foot)[a];
        return v;
    }();
    auto left = at(S::left_upper_leg);
    for (int a = 0; a < 3; ++a) left[a] -= at(S::right_upper_leg)[a];
    EXPECT_GT(fwd[0] * left[1] - fwd[1] * left[0], 0.5f * std::hypot(fwd[0], fwd[1]) * std::hypot(left[0], left[1]));
    for (const auto& q : f.q) EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-5);
}

// ---- the source over loopback ----

drivers::XsensOptions on_free_port(int actor = -1) {
    drivers::XsensOptions o;
    o.port = 0;
    o.wait_s = 5;
    o.actor = actor;
    return o;
}

struct Sending {
    drivers::XsensSource source;
    std::jthread sender;
    sim::XsensSendCounters sent;
    Sending(const sim::XsensPerformer& perf, const sim::XsensSendOptions& o, int actor = -1)
        : source(on_free_port(actor)) {
        sender = std::jthread([this, &perf, o](std::stop_token stop) {
            sent = sim::send_xsens(perf, "127.0.0.1", source.port(), o, stop);
        });
        source.wait_for_sender({});
    }
};

TEST(XsensSource, EveryPoseSentIsAFrameNumberedByTheTimeCode) {
    const sim::XsensPerformer perf = performer_of(sim_motion(1, 7));
    sim::XsensSendOptions o;
    o.speed = 4;
    o.per_datagram = 9;  // three datagrams a pose
    Sending s(perf, o);
    EventLog log;
    log.attach(s.source);
    const auto frames = capture(s.source, static_cast<std::size_t>(perf.frames()), 5s);
    s.sender.join();
    EXPECT_EQ(frames.size(), static_cast<std::size_t>(perf.frames()));
    EXPECT_EQ(s.source.setup().fps, perf.fps());
    EXPECT_EQ(counter(s.source, "lost"), 0);
    EXPECT_EQ(counter(s.source, "incomplete_poses"), 0);
    for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].index, static_cast<std::int64_t>(i));
    EXPECT_NE(log.detail_of("connected").find("character 0 (the first heard"), std::string::npos);
}

TEST(XsensSource, DropsReorderingAndTruncationAreCountedAndSurvived) {
    const sim::XsensPerformer perf = performer_of(sim_motion(2, 9));
    sim::XsensSendOptions o;
    o.speed = 4;
    o.drop = 0.05;
    o.reorder = 0.05;
    o.truncate = 0.05;
    o.per_datagram = 12;
    o.seed = 4;
    Sending s(perf, o);
    const auto frames = capture(s.source, static_cast<std::size_t>(perf.frames()), 2s);
    s.sender.join();
    ASSERT_GT(s.sent.dropped, 0);
    ASSERT_GT(s.sent.reordered, 0);
    ASSERT_GT(s.sent.truncated, 0);
    EXPECT_EQ(counter(s.source, "truncated"), s.sent.truncated);
    EXPECT_GT(counter(s.source, "late_datagrams"), 0);    // the reordered poses
    EXPECT_GT(counter(s.source, "incomplete_poses"), 0);  // a half of a pose truncated
    EXPECT_GT(counter(s.source, "lost"), 0);
    EXPECT_GT(frames.size(), static_cast<std::size_t>(perf.frames()) * 3 / 4);
    for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].index, frames[i - 1].index);
    // What came is where it was sent: numbered by the time code, every pose sent either a
    // frame or counted lost (to a frame or two of the time code's rounding to ms).
    EXPECT_NEAR(static_cast<double>(frames.size() + counter(s.source, "lost")), perf.frames(), 2);
    EXPECT_EQ(counter(s.source, "late"), 0);
}

TEST(XsensSource, ActorTakesOneCharacterOfThoseSharingThePort) {
    const sim::XsensPerformer perf = performer_of(sim_motion(1, 11));
    drivers::XsensSource source(on_free_port(1));
    sim::UdpSender sender("127.0.0.1", source.port());
    std::jthread feeding([&](std::stop_token stop) {
        for (int i = 0; i < perf.frames() && !stop.stop_requested(); ++i) {
            for (int character : {0, 1})
                for (const auto& d : sim::mvn_pose_datagrams(perf.frame(i), static_cast<std::uint32_t>(i),
                                                             static_cast<std::uint32_t>(i * 1000 / 120), character, 23))
                    sender.send(d);
            std::this_thread::sleep_for(2ms);
        }
    });
    source.wait_for_sender({});
    EXPECT_EQ(source.character(), 1);
    const auto frames = capture(source, 40, 3s);
    feeding.request_stop();
    feeding.join();
    EXPECT_GE(frames.size(), 40u);
    EXPECT_GT(counter(source, "other_characters"), 0);
}

TEST(XsensSource, AnotherSendersDatagramsAreRefusedAndAListenerOnTheLanIsWarnedAbout) {
    const sim::XsensPerformer perf = performer_of(sim_motion(1, 13));
    sim::XsensSendOptions o;
    o.speed = 4;
    Sending s(perf, o);
    sim::UdpSender stranger("127.0.0.1", s.source.port());
    EventLog log;
    log.attach(s.source);
    std::jthread noise([&](std::stop_token stop) {
        for (std::uint32_t i = 0; i < 50 && !stop.stop_requested(); ++i) {
            stranger.send(sim::mvn_pose_datagrams(perf.frame(0), 1000 + i, 99000, 0, 23)[0]);
            std::this_thread::sleep_for(1ms);
        }
    });
    const auto frames = capture(s.source, static_cast<std::size_t>(perf.frames()), 3s);
    noise.join();
    s.sender.join();
    EXPECT_EQ(counter(s.source, "other_senders"), 50);
    EXPECT_EQ(counter(s.source, "clock_jumps"), 0);  // the stranger's time code never reached the clock
    EXPECT_TRUE(s.source.warning().empty());
    drivers::XsensOptions lan = on_free_port();
    lan.host = "0.0.0.0";
    const drivers::XsensSource exposed(lan);
    EXPECT_NE(exposed.warning().find("listens beyond this computer"), std::string::npos);
}

TEST(XsensSource, TheUriNamesItsOptionsAndRefusesOthers) {
    const drivers::XsensOptions o = drivers::parse_xsens_uri("0.0.0.0:9800?actor=2&fps=60");
    EXPECT_EQ(o.host, "0.0.0.0");
    EXPECT_EQ(o.port, 9800);
    EXPECT_EQ(o.actor, 2);
    EXPECT_EQ(drivers::parse_xsens_uri("").port, 9763);
    EXPECT_EQ(drivers::parse_xsens_uri("").host, "127.0.0.1");
    auto refusal = [](const char* uri) {
        try {
            drivers::parse_xsens_uri(uri);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(refusal("9763?skeleton=x").find("actor, fps, wait, sender"), std::string::npos);
    EXPECT_NE(refusal("9763?actor=300").find("actor=300"), std::string::npos);
}

TEST(XsensSource, ReceivingDecodingAndNumberingAllocateNothing) {
    const sim::XsensPerformer perf = performer_of(sim_motion(3, 15));
    ASSERT_GE(perf.frames(), 301);
    drivers::XsensOptions o = on_free_port();
    o.fps = 120;
    drivers::XsensSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    std::vector<std::vector<Bytes>> poses;
    for (int i = 0; i < 301; ++i)
        poses.push_back(sim::mvn_pose_datagrams(perf.frame(i), static_cast<std::uint32_t>(i),
                                                static_cast<std::uint32_t>(10000 + i * 1000 / 120), 0, 12));
    auto send = [&](std::size_t i) {
        for (const Bytes& d : poses[i]) sender.send(d);
    };
    send(0);
    source.wait_for_sender({});
    const RunAllocations run = allocations_while_running(source, poses.size(), send);
    EXPECT_EQ(run.frames, 301);
    EXPECT_EQ(counter(source, "late_datagrams"), 2);  // both halves of the late pose
    EXPECT_EQ(run.allocations, 0u) << "heap allocations while 300 poses in 900 datagrams were received and decoded";
}

}  // namespace
}  // namespace kinedex::test
