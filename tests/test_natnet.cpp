// OptiTrack Motive's NatNet: the decoder against packets written byte by byte after the
// NatNet SDK's PacketClient.cpp (4.3) and NatNetClient.py (4.1) (server info, model
// descriptions and frames of NatNet 3.0 to 4.2, every section, the 4.1 byte counts), faults
// counted and survived (truncation, wrong sizes, bad values, reordering, other skeletons),
// the sim server's packets read back, the bone naming conventions, and the source over
// loopback against the sim server (the handshake, local and global bones, a skeleton of
// several, drops and truncation) allocating nothing once running.
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <future>
#include <thread>

#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/drivers/natnet_decoder.hpp"
#include "kinedex/drivers/natnet_source.hpp"
#include "kinedex/drivers/net.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/natnet_performer.hpp"
#include "kinedex/sim/udp_sender.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;
using drivers::NatNetVersion;

// ---- packets written by hand, after the SDK's client parsers ----

struct Packet {
    Bytes b;
    void i16(std::int16_t v) {
        b.push_back(static_cast<std::uint8_t>(v));
        b.push_back(static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) >> 8));
    }
    void i32(std::int32_t v) {
        for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(static_cast<std::uint32_t>(v) >> (8 * k)));
    }
    void f32(float f) {
        std::int32_t u = 0;
        std::memcpy(&u, &f, 4);
        i32(u);
    }
    void f64(double d) {
        std::uint64_t u = 0;
        std::memcpy(&u, &d, 8);
        for (int k = 0; k < 8; ++k) b.push_back(static_cast<std::uint8_t>(u >> (8 * k)));
    }
    void str(const std::string& s) {
        b.insert(b.end(), s.begin(), s.end());
        b.push_back(0);
    }
    void zeros(std::size_t n) { b.insert(b.end(), n, 0); }
    // sMessage header: message id, then the payload's size (both 2 bytes, little-endian).
    Bytes with_header(std::uint16_t id) const {
        Bytes out(4 + b.size());
        out[0] = static_cast<std::uint8_t>(id);
        out[1] = static_cast<std::uint8_t>(id >> 8);
        out[2] = static_cast<std::uint8_t>(b.size());
        out[3] = static_cast<std::uint8_t>(b.size() >> 8);
        std::copy(b.begin(), b.end(), out.begin() + 4);
        return out;
    }
    // A 4.1+ section's byte count, written after its items.
    std::size_t mark() {
        i32(0);
        return b.size();
    }
    void fill(std::size_t at) {
        const auto n = static_cast<std::uint32_t>(b.size() - at);
        for (int k = 0; k < 4; ++k) b[at - 4 + k] = static_cast<std::uint8_t>(n >> (8 * k));
    }
};

bool sized(NatNetVersion v) {
    return v.at_least(4, 1);
}

// UnpackRigidBodyDescription: name, id, parent id, offset, (4.2+) rotation offset, (3.0+)
// markers: positions, required labels, (4.0+) names.
void rb_description(Packet& p, NatNetVersion v, const std::string& name, int id, int parent, float x, float y, float z,
                    int markers = 0) {
    p.str(name);
    p.i32(id);
    p.i32(parent);
    for (float c : {x, y, z}) p.f32(c);
    if (v.at_least(4, 2))
        for (float c : {0.f, 0.f, 0.f, 1.f}) p.f32(c);
    p.i32(markers);
    for (int m = 0; m < markers; ++m)
        for (float c : {0.01f, 0.02f, 0.03f}) p.f32(c);
    for (int m = 0; m < markers; ++m) p.i32(m + 1);
    if (v.at_least(4, 0))
        for (int m = 0; m < markers; ++m) p.str("Marker" + std::to_string(m + 1));
}

// A skeleton "Alice" (id 3) of Hip (1, root), Ab (2, child of Hip) and LThigh (3, child of Hip).
const char* kBones[] = {"Alice_Hip", "Alice_Ab", "Alice_LThigh"};
const int kParents[] = {0, 1, 1};
const float kOffsets[3][3] = {{0, 0, 0}, {0, 0.1f, 0}, {0.09f, -0.05f, 0}};

Bytes model_packet(NatNetVersion v) {
    Packet p;
    p.i32(6);  // datasets
    auto dataset = [&](int type, auto&& body) {
        p.i32(type);
        const std::size_t at = sized(v) ? p.mark() : 0;
        body();
        if (sized(v)) p.fill(at);
    };
    dataset(0, [&] {  // marker set: name, marker count, names
        p.str("Alice");
        p.i32(2);
        p.str("Alice_LASI");
        p.str("Alice_RASI");
    });
    dataset(1, [&] { rb_description(p, v, "Wand", 7, -1, 0, 0, 0, 3); });
    dataset(3, [&] {  // force plate: id, serial, width, length, origin, 12x12 matrix, corners, types, channels
        p.i32(1);
        p.str("FP-1");
        p.zeros(4 * (2 + 3 + 144 + 12 + 2));
        p.i32(2);
        p.str("Fz");
        p.str("Mx");
    });
    dataset(4, [&] {  // device: id, name, serial, device type, channel data type, channels
        p.i32(2);
        p.str("NIDAQ");
        p.str("S-2");
        p.i32(1);
        p.i32(0);
        p.i32(1);
        p.str("AI0");
    });
    dataset(5, [&] {  // camera: name, position, orientation
        p.str("Prime 41 #1");
        p.zeros(28);
    });
    dataset(2, [&] {  // skeleton: name, id, bone count, bones
        p.str("Alice");
        p.i32(3);
        p.i32(3);
        for (int k = 0; k < 3; ++k)
            rb_description(p, v, kBones[k], k + 1, kParents[k], kOffsets[k][0], kOffsets[k][1], kOffsets[k][2]);
    });
    return p.with_header(5);
}

struct BonePose {
    std::int32_t id;
    float x, y, z, qx, qy, qz, qw;
};
// A bone turned by a·0.1 rad about Y, at (a/10, 1 + a/10, -a/10).
BonePose bone_pose(int skeleton, int bone) {
    const float a = 0.05f * static_cast<float>(bone);
    return {(skeleton << 16) | bone, 0.1f * bone, 1 + 0.1f * bone, -0.1f * bone, 0, std::sin(a), 0, std::cos(a)};
}

// UnpackFrameData: frame number, marker sets, legacy unlabeled markers, rigid bodies,
// skeletons, (4.1+) assets, labeled markers, force plates, devices, the suffix; each
// section's count followed (4.1+) by its byte count.
Bytes frame_packet(NatNetVersion v, std::int32_t number, double timestamp, const std::vector<int>& skeletons = {3},
                   bool end_tag = true) {
    Packet p;
    p.i32(number);
    auto section = [&](std::int32_t count, auto&& body) {
        p.i32(count);
        const std::size_t at = sized(v) ? p.mark() : 0;
        body();
        if (sized(v)) p.fill(at);
    };
    section(1, [&] {  // a marker set: name, markers
        p.str("Alice");
        p.i32(2);
        p.zeros(24);
    });
    section(2, [&] { p.zeros(24); });  // unlabeled markers
    section(1, [&] {                   // a rigid body: id, position, rotation, error, params
        p.i32(7);
        for (float c : {1.f, 2.f, 3.f, 0.f, 0.f, 0.f, 1.f, 0.001f}) p.f32(c);
        p.i16(1);
    });
    section(static_cast<std::int32_t>(skeletons.size()), [&] {
        for (int s : skeletons) {
            p.i32(s);
            p.i32(3);
            for (int bone = 1; bone <= 3; ++bone) {
                const BonePose b = bone_pose(s, bone);
                p.i32(b.id);
                for (float c : {b.x, b.y, b.z, b.qx, b.qy, b.qz, b.qw, 0.0004f}) p.f32(c);
                p.i16(1);
            }
        }
    });
    if (sized(v))
        section(1, [&] {  // an asset: id, rigid bodies, markers
            p.i32(9);
            p.i32(0);
            p.i32(0);
        });
    section(1, [&] {  // a labeled marker: id, position, size, params, residual
        p.i32((3 << 16) | 1);
        p.zeros(16);
        p.i16(0);
        p.f32(0.0001f);
    });
    section(1, [&] {  // a force plate: id, channels of frames
        p.i32(1);
        p.i32(2);
        p.i32(3);
        p.zeros(12);
        p.i32(1);
        p.zeros(4);
    });
    section(0, [] {});  // devices
    p.i32(0);           // time code, subframe
    p.i32(0);
    p.f64(timestamp);
    p.zeros(24);               // mid-exposure, received, transmit
    if (sized(v)) p.zeros(8);  // precision time stamp
    p.i16(0);                  // parameters
    if (end_tag) p.i32(0);     // end of data
    return p.with_header(7);
}

drivers::NatNetSkeletonDescription alice() {
    drivers::NatNetModel m;
    EXPECT_FALSE(drivers::parse_natnet_model(model_packet({4, 1}), {4, 1}, m).failed());
    return m.skeletons.at(0);
}

struct Frames final : drivers::NatNetFrameDecoder::Listener {
    std::vector<drivers::NatNetFrame> got;
    void frame(const drivers::NatNetFrame& f) override { got.push_back(f); }
};

// Whether the packet was taken (or read past): no fault.
bool feed(drivers::NatNetFrameDecoder& d, const Bytes& b) {
    return !d.feed(b).failed();
}

const NatNetVersion kVersions[] = {{3, 0}, {3, 1}, {4, 0}, {4, 1}, {4, 2}};

TEST(NatNetDecoder, TheServerInfoNamesMotiveAndItsNatNetVersion) {
    Packet p;
    std::string name = "Motive";
    name.resize(256, '\0');
    p.b.assign(name.begin(), name.end());
    for (int v : {3, 1, 0, 0, 4, 1, 0, 0}) p.b.push_back(static_cast<std::uint8_t>(v));
    p.zeros(8 + 2 + 1 + 4);  // clock frequency, data port, multicast, group (sSender_Server)
    drivers::NatNetServerInfo info;
    Fault fault;
    ASSERT_FALSE((fault = drivers::parse_natnet_server_info(p.with_header(1), info)).failed()) << fault.reason();
    EXPECT_EQ(info.application, "Motive");
    EXPECT_EQ(info.application_version[1], 1);
    EXPECT_EQ(info.natnet.major, 4);
    EXPECT_EQ(info.natnet.minor, 1);
    Bytes old = p.with_header(1);
    old[4 + 256 + 4] = 2;  // NatNet 2.x
    EXPECT_TRUE((fault = drivers::parse_natnet_server_info(old, info)).failed());
    EXPECT_EQ(fault.offset(), 4u + 256 + 4);
    EXPECT_STREQ(fault.reason(), "NatNet before 3.0");
    EXPECT_STREQ(fault.error("natnet:x: the server info").what(),
                 "natnet:x: the server info at byte 264: NatNet before 3.0");
    Bytes cut = p.with_header(1);
    cut.resize(100);
    EXPECT_TRUE((fault = drivers::parse_natnet_server_info(cut, info)).failed());
    EXPECT_EQ(fault.offset(), 2u);  // the header's size disagrees
    EXPECT_STREQ(fault.reason(), "shorter than its payload size says");
}

TEST(NatNetDecoder, TheModelDescriptionsGiveTheSkeletonsBonesInEveryVersion) {
    for (NatNetVersion v : kVersions) {
        SCOPED_TRACE(std::to_string(v.major) + "." + std::to_string(v.minor));
        drivers::NatNetModel m;
        Fault fault;
        ASSERT_FALSE((fault = drivers::parse_natnet_model(model_packet(v), v, m)).failed())
            << fault.reason() << " at byte " << fault.offset();
        EXPECT_EQ(m.marker_sets, 1);
        EXPECT_EQ(m.rigid_bodies, 1);
        EXPECT_EQ(m.others, 3);  // force plate, device, camera
        ASSERT_EQ(m.skeletons.size(), 1u);
        const auto& s = m.skeletons[0];
        EXPECT_EQ(s.name, "Alice");
        EXPECT_EQ(s.id, 3);
        ASSERT_EQ(s.bones.size(), 3u);
        EXPECT_EQ(s.bones[2].name, "Alice_LThigh");
        EXPECT_EQ(s.bones[2].id, 3);
        EXPECT_EQ(s.bones[2].parent, 1);
        EXPECT_FLOAT_EQ(s.bones[2].offset[0], 0.09f);
        EXPECT_FLOAT_EQ(s.bones[2].offset[1], -0.05f);
        // Cut anywhere, it is refused with an offset inside the packet.
        const Bytes whole = model_packet(v);
        for (std::size_t n = 0; n < whole.size(); n += 7) {
            Bytes cut(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
            EXPECT_TRUE((fault = drivers::parse_natnet_model(cut, v, m)).failed());
            EXPECT_LE(fault.offset(), whole.size());
        }
    }
    // 4.1+: an unknown description type is read past by its byte count; before, refused.
    Packet p;
    p.i32(1);
    p.i32(42);
    const std::size_t at = p.mark();
    p.zeros(10);
    p.fill(at);
    drivers::NatNetModel m;
    Fault fault;
    EXPECT_FALSE((fault = drivers::parse_natnet_model(p.with_header(5), {4, 1}, m)).failed()) << fault.reason();
    EXPECT_EQ(m.others, 1);
    EXPECT_TRUE((fault = drivers::parse_natnet_model(p.with_header(5), {3, 1}, m)).failed());
    EXPECT_STREQ(fault.reason(), "a description of an unknown type without its size");
}

TEST(NatNetDecoder, AFrameIsReadThroughEverySectionInEveryVersion) {
    for (NatNetVersion v : kVersions) {
        SCOPED_TRACE(std::to_string(v.major) + "." + std::to_string(v.minor));
        Frames frames;
        drivers::NatNetFrameDecoder d(frames, v, alice());
        ASSERT_TRUE(feed(d, frame_packet(v, 1234, 10.5, {5, 3}))) << "another skeleton first, then the followed";
        ASSERT_EQ(frames.got.size(), 1u);
        const drivers::NatNetFrame& f = frames.got[0];
        EXPECT_EQ(f.frame_number, 1234);
        EXPECT_DOUBLE_EQ(f.timestamp, 10.5);
        EXPECT_EQ(f.bone_count, 3);
        for (int bone = 1; bone <= 3; ++bone) {
            const BonePose b = bone_pose(3, bone);  // skeleton 3's, not 5's
            EXPECT_FLOAT_EQ(f.bones[bone - 1].p[1], b.y);
            EXPECT_FLOAT_EQ(f.bones[bone - 1].q[1], b.qy);  // x, y, z, w
            EXPECT_FLOAT_EQ(f.bones[bone - 1].q[3], b.qw);
        }
        // Without the 4-byte end-of-data tag the SDK's client reads, it is taken too.
        EXPECT_TRUE(feed(d, frame_packet(v, 1235, 10.51, {3}, false)));
        EXPECT_EQ(frames.got.size(), 2u);
        EXPECT_EQ(d.counters().frames, 2);
    }
}

TEST(NatNetDecoder, TruncatedAndMissizedPacketsAreRefusedWithTheirOffset) {
    for (NatNetVersion v : {NatNetVersion{3, 1}, NatNetVersion{4, 1}}) {
        Frames frames;
        drivers::NatNetFrameDecoder d(frames, v, alice());
        const Bytes whole = frame_packet(v, 1, 0.1);
        // Cut short with its header's size unchanged: truncated at every length.
        for (std::size_t n = 0; n < whole.size(); ++n) {
            Bytes cut(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
            Fault fault;
            EXPECT_TRUE((fault = d.feed(cut)).failed()) << n;
            EXPECT_LE(fault.offset(), whole.size());
        }
        EXPECT_EQ(d.counters().truncated, static_cast<std::int64_t>(whole.size()));
        // Cut short with its header saying so: the sections do not fit.
        for (std::size_t n = 8; n < whole.size() - 4; n += 5) {
            Packet p;
            p.b.assign(whole.begin() + 4, whole.begin() + static_cast<std::ptrdiff_t>(n));
            EXPECT_FALSE(feed(d, p.with_header(7))) << n;
        }
        Bytes longer = whole;
        longer.push_back(0);
        Fault fault;
        EXPECT_TRUE((fault = d.feed(longer)).failed());
        EXPECT_EQ(fault.offset(), 2u);
        EXPECT_TRUE(frames.got.empty());
        EXPECT_TRUE(feed(d, whole));
        EXPECT_EQ(frames.got.size(), 1u);
    }
    // 4.1: a section whose byte count disagrees with its skeletons.
    Frames frames;
    drivers::NatNetFrameDecoder d(frames, {4, 1}, alice());
    Bytes wrong = frame_packet({4, 1}, 1, 0.1);
    // The skeleton section's byte count: header 4, frame number 4, marker sets 4+4+6+4+24,
    // unlabeled 4+4+24, rigid bodies 4+4+38, skeleton count 4.
    const std::size_t at = 4 + 4 + (8 + 6 + 4 + 24) + (8 + 24) + (8 + 38) + 4;
    ASSERT_EQ(wrong[at], 4 + 4 + 3 * 38);
    wrong[at] += 2;
    EXPECT_TRUE(d.feed(wrong).failed());
    EXPECT_EQ(d.counters().wrong_sizes + d.counters().truncated, 1);
}

TEST(NatNetDecoder, BadValuesAreRefusedWholeAndNamedByOffset) {
    Frames frames;
    drivers::NatNetFrameDecoder d(frames, {3, 1}, alice());
    Bytes b = frame_packet({3, 1}, 1, 0.1);
    // Skeleton 3's second bone's position x: header 4, frame number 4, marker sets 4+6+4+24,
    // unlabeled 4+24, rigid bodies 4+38, skeleton count 4, id 4, bones 4, bone 1 38, id 4.
    const std::size_t x = 4 + 4 + (4 + 6 + 4 + 24) + (4 + 24) + (4 + 38) + 4 + 8 + 38 + 4;
    const float nan = std::nanf("");
    std::memcpy(&b[x], &nan, 4);
    Fault fault;
    EXPECT_TRUE((fault = d.feed(b)).failed());
    EXPECT_EQ(fault.offset(), x);
    EXPECT_STREQ(fault.reason(), "a value not finite or huge");
    Bytes unit = frame_packet({3, 1}, 1, 0.1);
    const float half = 0.5f;
    std::memcpy(&unit[x + 24], &half, 4);  // qw: not a rotation
    EXPECT_TRUE((fault = d.feed(unit)).failed());
    EXPECT_EQ(fault.offset(), x + 12);
    EXPECT_STREQ(fault.reason(), "a rotation not a unit quaternion");
    Bytes count = frame_packet({3, 1}, 1, 0.1);
    count[x - 4 - 38 - 4] = 250;  // 250 bones: past the SDK's 200
    EXPECT_TRUE((fault = d.feed(count)).failed());
    EXPECT_STREQ(fault.reason(), "a count or size out of range");
    EXPECT_EQ(d.counters().bad_values, 3);
    EXPECT_TRUE(frames.got.empty());
}

TEST(NatNetDecoder, LateRepeatedAndRestartedFramesAreToldApart) {
    Frames frames;
    drivers::NatNetFrameDecoder d(frames, {4, 1}, alice());
    feed(d, frame_packet({4, 1}, 100, 1.00));
    feed(d, frame_packet({4, 1}, 102, 1.02));
    feed(d, frame_packet({4, 1}, 101, 1.01));  // reordered
    feed(d, frame_packet({4, 1}, 102, 1.02));  // repeated
    feed(d, frame_packet({4, 1}, 103, 1.03));
    ASSERT_EQ(frames.got.size(), 3u);
    EXPECT_EQ(frames.got.back().frame_number, 103);
    EXPECT_EQ(d.counters().late, 2);
    // A new take: the frame number and the time stamp start again.
    feed(d, frame_packet({4, 1}, 0, 0.0));
    EXPECT_EQ(frames.got.size(), 4u);
    EXPECT_EQ(d.counters().sender_restarts, 1);
}

TEST(NatNetDecoder, OtherSkeletonsOtherMessagesAndAnotherModelAreCountedNotDelivered) {
    Frames frames;
    drivers::NatNetFrameDecoder d(frames, {4, 1}, alice());
    EXPECT_TRUE(feed(d, frame_packet({4, 1}, 1, 0.1, {5})));  // only skeleton 5: Alice not tracked
    EXPECT_EQ(d.counters().no_skeleton, 1);
    EXPECT_TRUE(feed(d, model_packet({4, 1})));
    EXPECT_EQ(d.counters().other_messages, 1);
    // Alice's bones renumbered (the asset was edited): the description no longer fits.
    drivers::NatNetSkeletonDescription other = alice();
    other.bones[2].id = 9;
    drivers::NatNetFrameDecoder e(frames, {4, 1}, other);
    EXPECT_FALSE(feed(e, frame_packet({4, 1}, 1, 0.1)));
    EXPECT_EQ(e.counters().wrong_model, 1);
    EXPECT_TRUE(frames.got.empty());
}

// ---- the sim server's packets, read back ----

sim::VmcPerformer vmc_of(const Motion& m) {
    const RigMap rig = map_rig(m.skeleton, m.path);
    return sim::VmcPerformer(m, rig, is_z_up(m, rig, UpAxis::automatic));
}
Motion sim_motion(double seconds, std::uint64_t seed, sim::Action action = sim::Action::idle) {
    return sim::make_session(sim::spec_for_duration({action}, seconds, seed)).motion;
}

TEST(NatNetPerformer, ItsPacketsReadBackExactlyInEveryLayout) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(1, 3)), true);
    for (NatNetVersion v : {NatNetVersion{3, 0}, NatNetVersion{3, 1}, NatNetVersion{4, 0}, NatNetVersion{4, 1}}) {
        SCOPED_TRACE(std::to_string(v.major) + "." + std::to_string(v.minor));
        sim::NatNetStreamLayout layout;
        layout.major = v.major;
        layout.minor = v.minor;
        drivers::NatNetServerInfo info;
        Fault fault;
        ASSERT_FALSE((fault = drivers::parse_natnet_server_info(sim::natnet_server_info_packet(layout), info)).failed())
            << fault.reason();
        EXPECT_EQ(info.natnet.major, v.major);
        drivers::NatNetModel model;
        ASSERT_FALSE(
            (fault = drivers::parse_natnet_model(sim::natnet_model_packet(perf, layout, 1), v, model)).failed())
            << fault.reason() << " at byte " << fault.offset();
        ASSERT_EQ(model.skeletons.size(), 2u);
        EXPECT_EQ(model.skeletons[1].name, "Skeleton2");
        const auto& s = model.skeletons[0];
        ASSERT_EQ(s.bones.size(), 21u);
        EXPECT_EQ(s.bones[6].name, "Skeleton_LUArm");
        EXPECT_EQ(s.bones[6].parent, 6);  // LShoulder
        Frames frames;
        drivers::NatNetFrameDecoder d(frames, v, s);
        ASSERT_TRUE(feed(d, sim::natnet_frame_packet(perf.frame(5), 5, 5 / 120.0, layout, 1)));
        ASSERT_EQ(frames.got.size(), 1u);
        for (int b = 0; b < 21; ++b) {
            EXPECT_FLOAT_EQ(frames.got[0].bones[b].p[1], perf.frame(5).p[b][1]);
            EXPECT_FLOAT_EQ(frames.got[0].bones[b].q[3], perf.frame(5).q[b][3]);
        }
    }
}

TEST(NatNetPerformer, SendsMotivesWorldYUpRightHandedInMetresWithLocalOffsets) {
    const sim::NatNetPerformer global(vmc_of(sim_motion(1, 5)), false);
    const auto& f = global.frame(0);
    auto at = [&f](int id) { return f.p[static_cast<std::size_t>(id - 1)]; };  // ids as Motive numbers them
    EXPECT_GT(at(5)[1], at(1)[1] + 0.4f);                                      // Head above Hip: up is +Y
    EXPECT_GT(at(1)[1], at(16)[1] + 0.6f);                                     // Hip above LFoot
    EXPECT_LT(at(1)[1], 2.0f);                                                 // metres
    // Right-handed: forward (LFoot to LToe) crossed with left (RThigh to LThigh) is up (+Y),
    // as Motive's Z (a body facing +Z) by X (its left) is Y.
    const float fx = at(20)[0] - at(16)[0], fz = at(20)[2] - at(16)[2];
    const float lx = at(14)[0] - at(17)[0], lz = at(14)[2] - at(17)[2];
    EXPECT_GT(fz * lx - fx * lz, 0.5f * std::hypot(fx, fz) * std::hypot(lx, lz));
    // Local: each bone at its offset from its parent, turned by its parent's rotation.
    const sim::NatNetPerformer local(vmc_of(sim_motion(1, 5)), true);
    for (int b = 1; b < 21; ++b)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(local.frame(0).p[b][k], local.offsets()[b][k], 1e-5) << b;
}

TEST(NatNetBones, MotivesFbxAndBvhNamingConventionsMapOntoTheHumanoidBones) {
    using B = HumanoidBone;
    auto bones_of = [](const std::string& skeleton, std::vector<std::string> names) {
        drivers::NatNetSkeletonDescription s;
        s.name = skeleton;
        for (std::size_t i = 0; i < names.size(); ++i) s.bones.push_back({names[i], static_cast<int>(i + 1), 0, {}});
        return drivers::natnet_humanoid_bones(s);
    };
    const auto motive = bones_of("Bob", {"Bob_Hip", "Bob_LUArm", "Bob_RToe", "Bob_LThumb1"});
    EXPECT_EQ(motive[0], static_cast<int>(B::hips));
    EXPECT_EQ(motive[1], static_cast<int>(B::left_upper_arm));
    EXPECT_EQ(motive[2], static_cast<int>(B::right_toes));
    EXPECT_EQ(motive[3], -1);
    EXPECT_EQ(bones_of("Bob", {"Hip", "LFArm"})[1], static_cast<int>(B::left_lower_arm));  // no prefix
    const auto fbx = bones_of("Bob", {"Bob_Hips", "Bob_LeftShoulder", "Bob_LeftArm", "Bob_Spine1"});
    EXPECT_EQ(fbx[1], static_cast<int>(B::left_shoulder));
    EXPECT_EQ(fbx[2], static_cast<int>(B::left_upper_arm));
    EXPECT_EQ(fbx[3], static_cast<int>(B::chest));
    // BVH's LeftShoulder is the upper arm (its collar the shoulder).
    const auto bvh = bones_of("Bob", {"Hips", "LeftCollar", "LeftShoulder", "LeftElbow", "Chest2"});
    EXPECT_EQ(bvh[1], static_cast<int>(B::left_shoulder));
    EXPECT_EQ(bvh[2], static_cast<int>(B::left_upper_arm));
    EXPECT_EQ(bvh[4], static_cast<int>(B::chest));
}

TEST(NatNetSource, TheUriNamesItsOptionsAndRefusesOthers) {
    const drivers::NatNetOptions o = drivers::parse_natnet_uri("10.0.0.5?multicast=&skeleton=Alice&up=z");
    EXPECT_EQ(o.server, "10.0.0.5");
    EXPECT_EQ(o.command_port, 1510);
    EXPECT_EQ(o.multicast, "239.255.42.99");
    EXPECT_EQ(o.skeleton, "Alice");
    EXPECT_TRUE(o.z_up);
    const drivers::NatNetOptions p = drivers::parse_natnet_uri("127.0.0.1:1600?coordinates=global&data_port=1700");
    EXPECT_EQ(p.command_port, 1600);
    EXPECT_EQ(p.data_port, 1700);
    EXPECT_EQ(p.coordinates, drivers::NatNetCoordinates::global);
    EXPECT_EQ(drivers::parse_natnet_uri("").server, "127.0.0.1");
    auto refusal = [](const char* uri) {
        try {
            drivers::parse_natnet_uri(uri);
        } catch (const std::exception& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(refusal("127.0.0.1?actor=2").find("multicast, skeleton"), std::string::npos);
    EXPECT_NE(refusal("127.0.0.1?coordinates=world").find("local or global"), std::string::npos);
    EXPECT_NE(refusal("127.0.0.1:0").find("command port"), std::string::npos);
}

// ---- the source over loopback, against the sim server ----

struct Serving {
    std::promise<int> port_promise;
    std::jthread server;
    sim::NatNetSendCounters sent;
    int port = 0;
    Serving(const sim::NatNetPerformer& perf, const sim::NatNetSendOptions& o) {
        server = std::jthread([this, &perf, o](std::stop_token stop) {
            sent = sim::serve_natnet(perf, "127.0.0.1", 0, o, stop, [this](int p) { port_promise.set_value(p); });
        });
        port = port_promise.get_future().get();
    }
};

drivers::NatNetOptions client_of(int port) {
    drivers::NatNetOptions o;
    o.command_port = port;
    o.wait_s = 5;
    return o;
}

TEST(NatNetSource, TheHandshakeGivesTheSkeletonAndEveryFrameSentComes) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(1, 7)), true);
    sim::NatNetSendOptions o;
    o.speed = 4;
    Serving s(perf, o);
    std::vector<std::string> notices;
    drivers::NatNetOptions c = client_of(s.port);
    c.notice = [&](const std::string& line) { notices.push_back(line); };
    drivers::NatNetSource source(c, {});
    EventLog log;
    log.attach(source);
    const auto frames = capture(source, static_cast<std::size_t>(perf.frames()), 5s);
    s.server.join();
    EXPECT_EQ(frames.size(), static_cast<std::size_t>(perf.frames()));
    EXPECT_EQ(source.server().application, "Motive");
    EXPECT_EQ(source.skeleton_name(), "Skeleton");
    EXPECT_TRUE(source.local_coordinates());
    EXPECT_EQ(source.setup().fps, perf.fps());
    EXPECT_EQ(counter(source, "lost"), 0);
    EXPECT_EQ(counter(source, "wrong_model"), 0);
    for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].index, static_cast<std::int64_t>(i));
    EXPECT_NE(log.detail_of("connected").find("NatNet 4.1"), std::string::npos);
    ASSERT_FALSE(notices.empty());
    EXPECT_NE(notices.back().find("local to their parents"), std::string::npos);
    EXPECT_EQ(s.sent.clients, 1);
}

TEST(NatNetSource, LocalAndGlobalBonesGiveTheSamePoseInEveryVersion) {
    const Motion m = sim_motion(1, 9, sim::Action::wave);
    std::vector<stream::SkeletonFrame> reference;
    for (bool local : {true, false})
        for (int major : {3, 4}) {
            SCOPED_TRACE(std::string(local ? "local " : "global ") + std::to_string(major));
            const sim::NatNetPerformer perf(vmc_of(m), local);
            sim::NatNetSendOptions o;
            o.speed = 0;
            o.layout.major = major;
            Serving s(perf, o);
            drivers::NatNetOptions c = client_of(s.port);
            c.fps = perf.fps();
            drivers::NatNetSource source(c, {});
            EXPECT_EQ(source.local_coordinates(), local);
            auto frames = capture(source, 60, 5s);
            s.server.join();
            ASSERT_GE(frames.size(), 60u);
            frames.resize(60);
            if (reference.empty()) {
                reference = frames;
                continue;
            }
            for (std::size_t f = 0; f < frames.size(); ++f)
                for (int k = 0; k < frames[f].channel_count; ++k)
                    EXPECT_NEAR(frames[f].channels[k], reference[f].channels[k], 2e-4) << f << " " << k;
        }
}

TEST(NatNetSource, SkeletonPicksOneOfSeveralAndAnUnknownOneIsNamed) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(1, 11)), true);
    sim::NatNetSendOptions o;
    o.speed = 4;
    o.extra_skeletons = 1;
    o.loop = true;
    {
        Serving s(perf, o);
        std::vector<std::string> notices;
        drivers::NatNetOptions c = client_of(s.port);
        c.notice = [&](const std::string& line) { notices.push_back(line); };
        drivers::NatNetSource first(c, {});
        EXPECT_EQ(first.skeleton_name(), "Skeleton");
        // Without ?skeleton every skeleton is a performer (tests/test_performers_cli.cpp).
        EXPECT_EQ(first.performers(), 2);
        EXPECT_EQ(first.performer_name(1), "Skeleton2");
        ASSERT_FALSE(notices.empty());
        EXPECT_NE(notices.front().find("2 performers, skeletons 'Skeleton', 'Skeleton2'"), std::string::npos)
            << notices.front();
        c.skeleton = "Skeleton2";
        drivers::NatNetSource second(c, {});
        EXPECT_EQ(second.skeleton_name(), "Skeleton2");
        EXPECT_GE(capture(second, 10, 3s).size(), 10u);
        c.skeleton = "Carol";
        try {
            drivers::NatNetSource none(c, {});
            ADD_FAILURE() << "no skeleton Carol";
        } catch (const std::exception& e) {
            EXPECT_NE(std::string(e.what()).find("no skeleton 'Carol' (it has 'Skeleton', 'Skeleton2')"),
                      std::string::npos)
                << e.what();
        }
        s.server.request_stop();
    }
}

TEST(NatNetSource, DropsReorderingAndTruncationAreCountedAndSurvived) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(2, 13)), true);
    sim::NatNetSendOptions o;
    o.speed = 4;
    o.drop = 0.05;
    o.reorder = 0.05;
    o.truncate = 0.05;
    o.seed = 4;
    Serving s(perf, o);
    drivers::NatNetSource source(client_of(s.port), {});
    const auto frames = capture(source, static_cast<std::size_t>(perf.frames()), 2s);
    s.server.join();
    ASSERT_GT(s.sent.dropped, 0);
    ASSERT_GT(s.sent.reordered, 0);
    ASSERT_GT(s.sent.truncated, 0);
    EXPECT_EQ(counter(source, "truncated"), s.sent.truncated);
    EXPECT_GT(counter(source, "late_packets"), 0);
    EXPECT_GT(counter(source, "lost"), 0);
    EXPECT_GT(frames.size(), static_cast<std::size_t>(perf.frames()) * 3 / 4);
    for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].index, frames[i - 1].index);
    // Every frame sent is a frame or counted lost (to a frame of the rounding).
    EXPECT_NEAR(static_cast<double>(frames.size() + counter(source, "lost")), perf.frames(), 2);
}

TEST(NatNetSource, AMotiveRestartedOnItsPortIsAskedAgainAndFollowedInANewRun) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(1, 19)), true);
    sim::NatNetSendOptions o;
    o.speed = 4;
    Serving first(perf, o);
    drivers::NatNetSource source(client_of(first.port), {});
    EventLog log;
    log.attach(source);
    sim::NatNetSendCounters again;
    std::jthread restarted([&](std::stop_token stop) {
        first.server.join();
        // Past the 2 s after which the client asks to connect again; the new Motive knows
        // no client, and its frame numbers and time stamps start from 0 again.
        std::this_thread::sleep_for(2500ms);
        if (!stop.stop_requested()) again = sim::serve_natnet(perf, "127.0.0.1", first.port, o, stop);
    });
    const auto frames = capture(source, static_cast<std::size_t>(2 * perf.frames()), 8s);
    restarted.request_stop();  // a Motive no client reached waits for one until stopped
    restarted.join();
    EXPECT_EQ(again.clients, 1) << "the client connected to the restarted Motive";
    EXPECT_GE(frames.size(), static_cast<std::size_t>(2 * perf.frames()) - 2);
    EXPECT_EQ(counter(source, "late_packets"), 0) << "the new run's frames are not older ones";
    EXPECT_EQ(counter(source, "lost"), 0) << "the silence is not lost frames";
    for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].index, frames[i - 1].index);
    EXPECT_GE(log.count("silent"), 1);
    EXPECT_GE(log.count("resumed"), 1);
}

TEST(NatNetSource, PacketsFromAnotherAddressThanMotivesAreRefusedUndecoded) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(1, 21)), true);
    sim::NatNetSendOptions o;
    o.speed = 2;
    Serving s(perf, o);
    drivers::NatNetSource source(client_of(s.port), {});
    drivers::UdpReceiver stranger("127.0.0.2", 0);  // another address on loopback
    const drivers::SenderAddress to = drivers::resolve_udp_address("127.0.0.1", source.port(), "test");
    std::jthread noise([&](std::stop_token stop) {
        const Bytes forged = sim::natnet_frame_packet(perf.frame(0), 99999, 999.0, sim::NatNetStreamLayout{});
        for (int i = 0; i < 50 && !stop.stop_requested(); ++i) {
            stranger.send_to(forged.data(), forged.size(), to);
            std::this_thread::sleep_for(1ms);
        }
    });
    const auto frames = capture(source, static_cast<std::size_t>(perf.frames()), 4s);
    noise.join();
    s.server.join();
    EXPECT_EQ(counter(source, "other_senders"), 50);
    EXPECT_EQ(counter(source, "clock_jumps"), 0) << "the forged time stamp never reached the clock";
    EXPECT_EQ(counter(source, "sender_restarts"), 0);
    EXPECT_EQ(frames.size(), static_cast<std::size_t>(perf.frames()));
    EXPECT_TRUE(source.warning().empty()) << "a loopback client is not heard beyond this computer";
}

TEST(NatNetSource, NoServerIsNamedWithinTheWait) {
    const int port = free_local_port(SOCK_DGRAM);
    drivers::NatNetOptions c = client_of(port);
    c.wait_s = 0.6;
    try {
        drivers::NatNetSource source(c, {});
        ADD_FAILURE() << "no server";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("no answer from Motive's command port"), std::string::npos) << e.what();
    }
}

TEST(NatNetSource, MulticastFramesComeToTheGroupsDataPortWhereTheHostRoutesMulticast) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(1, 17)), true);
    sim::NatNetSendOptions o;
    o.speed = 4;
    o.multicast = "239.255.42.99";
    o.data_port = free_local_port(SOCK_DGRAM);
    o.wait_s = 5;
    std::unique_ptr<Serving> s;
    try {
        s = std::make_unique<Serving>(perf, o);
    } catch (const std::exception& e) {
        GTEST_SKIP() << "the sim server cannot send to a multicast group here: " << e.what();
    }
    drivers::NatNetOptions c = client_of(s->port);
    c.multicast = o.multicast;
    c.data_port = o.data_port;
    c.wait_s = 3;
    try {
        drivers::NatNetSource source(c, {});
        EXPECT_FALSE(source.warning().empty()) << "a multicast group is heard beyond this computer";
        const auto frames = capture(source, 30, 3s);
        EXPECT_GE(frames.size(), 30u);
        EXPECT_EQ(counter(source, "truncated"), 0);
    } catch (const std::exception& e) {
        // Loopback in a container often has no multicast route: said, not failed.
        GTEST_SKIP() << "multicast over loopback does not reach the group here: " << e.what();
    }
    s->server.request_stop();
}

// A Motive's command port and nothing more (the test sends the frames itself): each
// request is answered with what `answer` gives for its message id (null: nothing), sent
// back to the request's sender, on a thread of its own until destroyed.
class MotiveCommandPort {
public:
    using Answer = std::function<const Bytes*(std::uint8_t message_id)>;
    explicit MotiveCommandPort(Answer answer)
        : thread_([this, answer = std::move(answer)](std::stop_token stop) {
              std::vector<std::uint8_t> buf(2048);
              while (!stop.stop_requested()) {
                  bool truncated = false;
                  drivers::SenderAddress from;
                  const int n = socket_.receive_from(buf.data(), buf.size(), 20, truncated, from);
                  if (n < 4) continue;
                  if (const Bytes* reply = answer(buf[0])) socket_.send_to(reply->data(), reply->size(), from);
              }
          }) {}
    int port() const { return socket_.port(); }

private:
    drivers::UdpReceiver socket_{"127.0.0.1", 0};
    std::jthread thread_;  // after the socket: made once the socket is, stopped before it goes
};

constexpr std::uint8_t kConnectId = static_cast<std::uint8_t>(drivers::NatNetMessage::connect);
constexpr std::uint8_t kModelRequestId = static_cast<std::uint8_t>(drivers::NatNetMessage::request_model_def);

// A Motive answering the handshake only.
struct HandshakeOnly {
    const Bytes info, model;
    MotiveCommandPort command{[this](std::uint8_t id) -> const Bytes* {
        return id == kConnectId ? &info : id == kModelRequestId ? &model : nullptr;
    }};
};

// Opens the source while `first` is sent every 20 ms: the opening waits for a frame.
void connect_while_sending(drivers::NatNetSource& source, sim::UdpSender& sender, const Bytes& first) {
    std::jthread sending([&](std::stop_token stop) {
        while (!stop.stop_requested()) {
            sender.send(first);
            std::this_thread::sleep_for(20ms);
        }
    });
    source.connect({});
}

// The command socket's replies lost or malformed are counted as the frames' socket's are: a
// Motive whose first answer to NAT_CONNECT is not a NatNet packet (a size past its end) and
// whose first answer to NAT_REQUEST_MODELDEF is lost is asked again each time, and both are
// counted (before, both were read past without a count).
TEST(NatNetSource, CommandRepliesLostOrMalformedAreCounted) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(1, 7)), true);
    const sim::NatNetStreamLayout layout;
    const Bytes info = sim::natnet_server_info_packet(layout), model = sim::natnet_model_packet(perf, layout);
    const Bytes malformed = {static_cast<std::uint8_t>(drivers::NatNetMessage::server_info), 0, 100, 0};
    std::atomic<int> connects{0}, requests{0};
    MotiveCommandPort motive([&](std::uint8_t id) -> const Bytes* {
        if (id == kConnectId) return connects++ == 0 ? &malformed : &info;
        if (id == kModelRequestId) return requests++ == 0 ? nullptr : &model;
        return nullptr;
    });
    drivers::NatNetOptions c = client_of(motive.port());
    c.fps = 120;
    drivers::NatNetSource source(c);
    sim::UdpSender sender("127.0.0.1", source.port());
    connect_while_sending(source, sender, sim::natnet_frame_packet(perf.frame(0), 0, 10, layout));
    EXPECT_EQ(connects.load(), 2);
    EXPECT_EQ(requests.load(), 2);
    EXPECT_EQ(counter(source, "command_malformed"), 1);
    // The connect after the malformed answer, and the model request after the lost one.
    EXPECT_EQ(counter(source, "command_unanswered"), 2);
    EXPECT_EQ(counter(source, "command_kernel_dropped"), 0);  // unicast: the frames' socket's count
    EXPECT_EQ(counter(source, "truncated") + counter(source, "wrong_sizes"), 0) << "not a frame's fault";
}

TEST(NatNetSource, ReceivingDecodingAndNumberingAllocateNothing) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(3, 15)), true);
    ASSERT_GE(perf.frames(), 301);
    const sim::NatNetStreamLayout layout;
    HandshakeOnly motive{sim::natnet_server_info_packet(layout), sim::natnet_model_packet(perf, layout)};
    drivers::NatNetOptions c = client_of(motive.command.port());
    c.fps = 120;
    drivers::NatNetSource source(c);
    std::vector<Bytes> packets;
    for (int i = 0; i < 301; ++i) packets.push_back(sim::natnet_frame_packet(perf.frame(i), i, 10 + i / 120.0, layout));
    sim::UdpSender sender("127.0.0.1", source.port());
    connect_while_sending(source, sender, packets[0]);
    const RunAllocations run =
        allocations_while_running(source, packets.size(), [&](std::size_t i) { sender.send(packets[i]); });
    EXPECT_EQ(run.frames, 301);
    EXPECT_EQ(run.allocations, 0u) << "heap allocations while 300 NatNet frames were received and decoded";
}

// ---- a skeleton walking in once the stream runs ----

int frames_of(const std::vector<stream::SkeletonFrame>& frames, int performer) {
    return static_cast<int>(
        std::count_if(frames.begin(), frames.end(), [&](const auto& f) { return f.performer == performer; }));
}

// A skeleton Motive first describes and streams once the stream runs is asked about again
// (NAT_REQUEST_MODELDEF), taken in as performer 1 under its asset's name and numbered from
// its first frame on: with Motive's "tracked models changed" flag on that frame, and
// without it (the unknown skeleton id alone).
TEST(NatNetSource, ASkeletonWalkingInWhileRunningIsDescribedAgainAndTakenIn) {
    const sim::NatNetPerformer first(vmc_of(sim_motion(2, 23)), true);
    const sim::NatNetPerformer second(vmc_of(sim_motion(2, 24, sim::Action::wave)), true);
    const std::array<const sim::NatNetPerformer*, 2> both{&first, &second};
    constexpr int kWalksIn = 60;
    for (bool flagged : {true, false}) {
        SCOPED_TRACE(flagged ? "flagged" : "the unknown id alone");
        sim::NatNetSendOptions o;
        o.speed = 2;
        o.late_from = kWalksIn;
        o.flag_models_changed = flagged;
        std::promise<int> port;
        std::jthread server([&](std::stop_token stop) {
            sim::serve_natnet(both, "127.0.0.1", 0, o, stop, [&](int p) { port.set_value(p); });
        });
        drivers::NatNetSource source(client_of(port.get_future().get()), {});
        EXPECT_EQ(source.performers(), 1);
        EventLog log;
        log.attach(source);
        // Motive streams until the longest take ends (the other holds its last pose).
        const int sent = std::max(first.frames(), second.frames()), late_frames = sent - kWalksIn;
        // The capture ends within the tolerances below of the stream's end.
        const auto frames = capture(source, static_cast<std::size_t>(sent + late_frames - 12), 5s);
        server.join();
        EXPECT_EQ(source.performers(), 2);
        EXPECT_EQ(source.performer_name(1), "Skeleton2");
        EXPECT_EQ(counter(source, "late_bodies"), 1);
        EXPECT_EQ(counter(source, "other_bodies"), 0);
        EXPECT_GE(counter(source, "model_requests"), 1);
        EXPECT_EQ(counter(source, "models_changed"), flagged ? 1 : 0);
        EXPECT_EQ(counter(source, "late_refused"), 0);
        EXPECT_GE(frames_of(frames, 0), sent - 12);
        // From its first frame on, less those before the description's round trip (a tick of
        // the source thread, 20 ms: 5 frames at twice 120 frames/s).
        EXPECT_GE(frames_of(frames, 1), late_frames - 10);
        EXPECT_LE(frames_of(frames, 1), late_frames);
        std::int64_t last = -1;
        for (const auto& f : frames) {
            if (f.performer != 1) continue;
            EXPECT_GT(f.index, last);
            last = f.index;
            for (int k = 0; k < f.channel_count; ++k) ASSERT_TRUE(std::isfinite(f.channels[k]));
        }
        EXPECT_EQ(log.count("malformed"), 0);
    }
}

// A Motive whose descriptions change when the test says: the first skeleton alone, then
// both. The test sends the frames itself.
struct ChangingMotive {
    const Bytes info, one, two;
    std::atomic<bool> both{false};
    std::atomic<bool> lose_next{false};  // the next request goes unanswered
    std::atomic<int> model_requests{0};
    MotiveCommandPort command{[this](std::uint8_t id) -> const Bytes* {
        if (id == kConnectId) return &info;
        if (id != kModelRequestId) return nullptr;
        ++model_requests;
        if (lose_next.exchange(false)) return nullptr;
        return both ? &two : &one;
    }};
};

// 301 frames of the performer twice, the second skeleton walking in at frame
// kLateSkeletonWalksIn, whose frame carries `flags` (Motive's "models changed" bit 0x02, or 0).
constexpr int kLateSkeletonWalksIn = 20;
std::vector<Bytes> walking_in_packets(const sim::NatNetPerformer& perf, const sim::NatNetStreamLayout& layout,
                                      std::uint16_t flags) {
    std::vector<Bytes> packets;
    for (int i = 0; i < 301; ++i) {
        const std::array<const sim::MotiveFramePose*, 2> poses{&perf.frame(i), &perf.frame(i)};
        packets.push_back(sim::natnet_frame_packet(std::span(poses).first(i < kLateSkeletonWalksIn ? 1 : 2), i,
                                                   10 + i / 120.0, layout, i == kLateSkeletonWalksIn ? flags : 0));
    }
    return packets;
}

// Taking a late skeleton in allocates nothing once running, its asset's name past the
// string's small-string room: its description read in place from the packet, a follower
// made at the opening with room for any skeleton's bones, its name latched in fixed room.
TEST(NatNetSource, ALateSkeletonWithALongNameIsTakenInWithoutAllocating) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(3, 15)), true);
    ASSERT_GE(perf.frames(), 301);
    sim::NatNetStreamLayout layout;
    layout.skeleton = "Performer_with_a_long_asset_name";  // 32 bytes; the late one's 33
    const std::array<const sim::NatNetPerformer*, 1> one{&perf};
    const std::array<const sim::NatNetPerformer*, 2> two{&perf, &perf};
    ChangingMotive motive{sim::natnet_server_info_packet(layout), sim::natnet_model_packet(one, layout),
                          sim::natnet_model_packet(two, layout)};
    drivers::NatNetOptions c = client_of(motive.command.port());
    c.fps = 120;
    drivers::NatNetSource source(c);
    const std::vector<Bytes> packets = walking_in_packets(perf, layout, 0x02);
    sim::UdpSender sender("127.0.0.1", source.port());
    connect_while_sending(source, sender, packets[0]);
    EXPECT_EQ(source.performers(), 1);
    const int asked_at_opening = motive.model_requests.load();
    const RunAllocations run = allocations_while_running(source, packets.size(), [&](std::size_t i) {
        if (i == kLateSkeletonWalksIn) motive.both = true;
        sender.send(packets[i]);
    });
    EXPECT_EQ(run.allocations, 0u) << "heap allocations while a late skeleton was described and taken in";
    EXPECT_GT(motive.model_requests.load(), asked_at_opening);
    EXPECT_EQ(source.performers(), 2);
    EXPECT_EQ(source.performer_name(1), "Performer_with_a_long_asset_name2");
    EXPECT_EQ(source.fixed_performer_name(1).view(), "Performer_with_a_long_asset_name2");
    EXPECT_GE(run.frames_of[1], 100);
    EXPECT_EQ(counter(source, "late_bodies"), 1);
}

// Once running, a late skeleton's description asked for and lost is asked for again, counted.
TEST(NatNetSource, ALostAnswerForALateSkeletonIsAskedAgainAndCounted) {
    const sim::NatNetPerformer perf(vmc_of(sim_motion(3, 15)), true);
    ASSERT_GE(perf.frames(), 301);
    const sim::NatNetStreamLayout layout;
    const std::array<const sim::NatNetPerformer*, 1> one{&perf};
    const std::array<const sim::NatNetPerformer*, 2> two{&perf, &perf};
    ChangingMotive motive{sim::natnet_server_info_packet(layout), sim::natnet_model_packet(one, layout),
                          sim::natnet_model_packet(two, layout)};
    drivers::NatNetOptions c = client_of(motive.command.port());
    c.fps = 120;
    drivers::NatNetSource source(c);
    const std::vector<Bytes> packets = walking_in_packets(perf, layout, 0);
    sim::UdpSender sender("127.0.0.1", source.port());
    connect_while_sending(source, sender, packets[0]);
    const int asked_at_opening = motive.model_requests.load();
    motive.lose_next = true;
    // 1.5 s of frames: past the half second after which an unanswered request is made again.
    allocations_while_running(source, packets.size(), [&](std::size_t i) {
        if (i == kLateSkeletonWalksIn) motive.both = true;
        sender.send(packets[i]);
        std::this_thread::sleep_for(5ms);
    });
    EXPECT_GE(motive.model_requests.load(), asked_at_opening + 2);
    EXPECT_GE(counter(source, "command_unanswered"), 1);
    EXPECT_EQ(counter(source, "command_malformed"), 0);
    EXPECT_EQ(counter(source, "late_bodies"), 1) << "taken in once asked again";
}

}  // namespace
}  // namespace kinedex::test
