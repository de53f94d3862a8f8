// Live input from the trackers people own: the OSC reader, the VMC decoder and source,
// the Axis decoder and source, the frame clock, the recorder. Senders run over loopback
// in the test process (sim/'s VMC performer and Axis broadcaster).
#include <arpa/inet.h>
#include <lo/lo.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <mutex>
#include <thread>

#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"
#include "kinedex/drivers/axis_decoder.hpp"
#include "kinedex/drivers/axis_source.hpp"
#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/osc_reader.hpp"
#include "kinedex/drivers/vmc_decoder.hpp"
#include "kinedex/drivers/vmc_source.hpp"
#include "kinedex/sim/axis_broadcaster.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/udp_sender.hpp"
#include "kinedex/sim/vmc_performer.hpp"
#include "kinedex/stream/pipeline.hpp"
#include "kinedex/stream/recorder.hpp"
#include "tests/live_fixtures.hpp"
#include "tests/socket_waits.hpp"
#include "tests/stream_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using namespace std::chrono_literals;

// ---- OSC ----

struct Visit final : drivers::OscVisitor {
    std::string log;
    void bundle_begin() override { log += "["; }
    void bundle_end() override { log += "]"; }
    void message(drivers::OscMessage& m) override {
        log += std::string(m.address()) + ":" + std::string(m.types()) + ";";
        std::string_view s;
        float f = 0;
        std::int32_t i = 0;
        for (char t : m.types()) {
            if (t == 's' && m.next_string(s)) log += std::string(s) + ",";
            if (t == 'f' && m.next_float(f)) log += std::to_string(static_cast<int>(f * 10)) + ",";
            if (t == 'i' && m.next_int(i)) log += std::to_string(i) + ",";
        }
    }
};

std::vector<std::uint8_t> serialise(lo_bundle b) {
    std::size_t size = 0;
    void* data = lo_bundle_serialise(b, nullptr, &size);
    std::vector<std::uint8_t> out(static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
    std::free(data);
    return out;
}

std::vector<std::uint8_t> nested_bundle() {
    lo_bundle outer = lo_bundle_new(LO_TT_IMMEDIATE), inner = lo_bundle_new(LO_TT_IMMEDIATE);
    lo_message a = lo_message_new(), b = lo_message_new();
    lo_message_add_string(a, "Hips");
    lo_message_add_float(a, 1.5f);
    lo_message_add_int32(a, -7);
    lo_message_add_float(b, 0.25f);
    lo_bundle_add_message(outer, "/a", a);
    lo_bundle_add_message(inner, "/b", b);
    lo_bundle_add_bundle(outer, inner);
    auto bytes = serialise(outer);
    lo_bundle_free_recursive(outer);
    return bytes;
}

TEST(OscReader, ReadsWhatLibloWritesNestedBundlesIncluded) {
    const auto bytes = nested_bundle();
    Visit v;
    const Fault fault = drivers::read_osc_packet(bytes, v);
    ASSERT_FALSE(fault.failed()) << fault.reason() << " at byte " << fault.offset();
    EXPECT_EQ(v.log, "[/a:sfi;Hips,15,-7,[/b:f;2,]]");
}

TEST(OscReader, EveryTruncationAndCorruptionIsRefusedWholeWithItsOffset) {
    const auto bytes = nested_bundle();
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        // Cut after the header or after the first element, it is a shorter bundle.
        if (n == 16 || n == 48) continue;
        Visit v;
        Fault fault;
        EXPECT_TRUE((fault = drivers::read_osc_packet({bytes.data(), n}, v)).failed()) << n;
        EXPECT_EQ(v.log, "") << "a refused packet delivers nothing (" << n << " bytes)";
        EXPECT_LE(fault.offset(), n);
    }
    // An element size past the end, an unknown type tag, an address without '/'.
    auto corrupt = [&](std::size_t at, std::uint8_t value) {
        auto b = bytes;
        b[at] = value;
        Visit v;
        const Fault fault = drivers::read_osc_packet(b, v);
        return std::pair(!fault.failed(), fault.offset());
    };
    EXPECT_FALSE(corrupt(16, 0x7f).first);                         // the first element's size
    EXPECT_EQ(corrupt(20, 'x').second, 20u) << "address not '/'";  // "/a" -> "xa"
    EXPECT_FALSE(corrupt(25, 'X').first) << "unknown type tag";    // ",sfi" -> ",Xfi"
}

// ---- VMC ----

Pose joints_of(const stream::StreamSetup& s, const stream::SkeletonFrame& f) {
    const RotationFkPlan plan(s.skeleton, s.rig, s.z_up);
    RotationFkPlan::Context context(plan);
    Pose p;
    plan.run({f.channels.data(), static_cast<std::size_t>(plan.frame_size())}, p, context);
    return p;
}

// The pose sent a few times over loopback, as the features see it.
Pose vmc_pose(const sim::VmcFramePoses& pose) {
    drivers::VmcOptions o;
    o.port = 0;
    o.fps = 60;
    drivers::VmcSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    for (int i = 0; i < 3; ++i)
        for (const auto& packet : sim::vmc_frame_packets(pose, i / 60.0, false)) sender.send(packet);
    source.wait_for_sender({});
    const auto frames = capture(source, 3);
    EXPECT_EQ(frames.size(), 3u);
    return frames.empty() ? Pose{} : joints_of(source.setup(), frames.back());
}

// Unity's rotation of the arm from sideways (along -X for the left arm) to `to`: about Y
// by 90 degrees to point forward (+Z), about Z by -90 degrees to point up (+Y).
void turn_left_arm(sim::VmcFramePoses& f, char to) {
    const float h = std::sqrt(0.5f);
    f.bones[static_cast<int>(HumanoidBone::left_upper_arm)].q =
        to == 'f' ? std::array<float, 4>{0, h, 0, h} : std::array<float, 4>{0, 0, -h, h};
}

TEST(VmcSource, UnitysLeftHandedPoseReachesTheFeaturesRightHanded) {
    // Left = +X, facing +Z, Y up, as spec §2.3 (and test_support's t_pose) has it.
    const Pose rest = vmc_pose(unity_t_pose());
    EXPECT_GT(rest[lwrist].x, 0.4f) << "the left hand on the body's left";
    EXPECT_LT(rest[rwrist].x, -0.4f);
    EXPECT_GT(rest[ltoes].z, rest[lankle].z) << "the toes ahead, facing +Z";
    EXPECT_NEAR(rest[neck].y - rest[root].y, 0.5f, 1e-4f);

    sim::VmcFramePoses forward = unity_t_pose();
    turn_left_arm(forward, 'f');
    const FrameCodes f = features_of(vmc_pose(forward));
    EXPECT_TRUE(bit(f, "lhand_front")) << "Unity's +Z is in front of the body";
    EXPECT_FALSE(bit(f, "rhand_front"));

    sim::VmcFramePoses up = unity_t_pose();
    turn_left_arm(up, 'u');
    const FrameCodes u = features_of(vmc_pose(up));
    EXPECT_TRUE(bit(u, "lhand_raised")) << "a left-hand raise in Unity is the left hand's";
    EXPECT_FALSE(bit(u, "rhand_raised"));
}

struct Frames final : drivers::VmcDecoder::Listener {
    int count = 0;
    drivers::VmcFrame last;
    void frame(const drivers::VmcFrame& f) override {
        ++count;
        last = f;
    }
};

std::vector<std::uint8_t> message(const char* path, const char* types, std::initializer_list<float> floats,
                                  const char* name = nullptr) {
    lo_message m = lo_message_new();
    for (const char* t = types; *t; ++t) {
        if (*t == 's') lo_message_add_string(m, name);
        if (*t == 'i') lo_message_add_int32(m, 1);
    }
    for (float v : floats) lo_message_add_float(m, v);
    std::size_t size = 0;
    void* data = lo_message_serialise(m, path, nullptr, &size);
    std::vector<std::uint8_t> out(static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
    std::free(data);
    lo_message_free(m);
    return out;
}

TEST(VmcDecoder, BundledAndLooseSendersGiveOneFrameEach) {
    for (bool loose : {false, true}) {
        Frames frames;
        drivers::VmcDecoder decoder(frames);
        for (int i = 0; i < 4; ++i)
            for (const auto& p : sim::vmc_frame_packets(unity_t_pose(), i * 0.01, loose)) decoder.feed(p);
        EXPECT_EQ(frames.count, 4) << (loose ? "loose" : "bundled");
        EXPECT_TRUE(frames.last.has_time);
        EXPECT_NEAR(frames.last.sender_time, 0.03, 1e-6);
    }
}

TEST(VmcDecoder, BadMessagesAreCountedAndSkippedAndAHalfFrameIsNotAFrame) {
    Frames frames;
    drivers::VmcDecoder decoder(frames);
    Fault fault;
    const float nan = std::nanf("");
    decoder.feed(message("/VMC/Ext/Bone/Pos", "s", {0, 1, 0}, "Hips"));                 // 3 floats, not 7
    decoder.feed(message("/VMC/Ext/Bone/Pos", "s", {0, nan, 0, 0, 0, 0, 1}, "Hips"));   // NaN
    decoder.feed(message("/VMC/Ext/Bone/Pos", "s", {0, 1e9f, 0, 0, 0, 0, 1}, "Hips"));  // huge
    decoder.feed(message("/VMC/Ext/Bone/Pos", "s", {0, 1, 0, 0, 0, 0, 0}, "Hips"));     // no rotation
    decoder.feed(message("/VMC/Ext/Bone/Pos", "s", {0, 1, 0, 0, 0, 0, 1}, "Tail"));     // unknown
    decoder.feed(message("/VMC/Ext/Root/Pos", "s", {0, 0, 0, 0, 0, 1}, "root"));        // 6 floats, not 7
    const std::vector<std::uint8_t> garbage = {'/', 'V', 'M', 'C', 1, 2, 3};
    fault = decoder.feed(garbage);
    EXPECT_TRUE(fault.failed());
    EXPECT_STREQ(fault.reason(), "a size not a multiple of 4");
    EXPECT_EQ(fault.offset(), garbage.size());
    // Frames without the left hand (loose messages: the second closes the first): nothing
    // the features could use.
    for (int i = 0; i < 2; ++i)
        for (const auto& p : sim::vmc_frame_packets(unity_t_pose(), i, true)) {
            std::string_view text(reinterpret_cast<const char*>(p.data()), p.size());
            if (text.find("LeftHand") == std::string_view::npos) decoder.feed(p);
        }
    const drivers::VmcCounters& c = decoder.counters();
    EXPECT_EQ(c.wrong_arguments, 2);
    EXPECT_EQ(c.bad_values, 3);
    EXPECT_EQ(c.unknown_bones, 1);
    EXPECT_EQ(c.malformed_packets, 1);
    EXPECT_EQ(frames.count, 0);
    EXPECT_GE(c.incomplete_frames, 1);
}

TEST(HumanoidRig, MissingBonesAreNamedAndOptionalOnesMayBeAbsent) {
    std::array<bool, kHumanoidBoneCount> present{};
    std::array<Eigen::Vector3d, kHumanoidBoneCount> at{};
    for (auto& p : at) p = Eigen::Vector3d(0, 0.1, 0);
    present.fill(true);
    present[static_cast<int>(HumanoidBone::left_hand)] = false;
    present[static_cast<int>(HumanoidBone::right_lower_leg)] = false;
    EXPECT_EQ(error_of([&] {
                  try {
                      humanoid_skeleton(present, at);
                  } catch (const Error& e) {
                      throw InputError(e.what());
                  }
              }),
              "the stream lacks bones the 24 standard joints need: RightLowerLeg, LeftHand");
    present.fill(true);
    for (HumanoidBone b : {HumanoidBone::neck, HumanoidBone::upper_chest, HumanoidBone::chest, HumanoidBone::left_toes,
                           HumanoidBone::left_shoulder, HumanoidBone::left_middle_proximal})
        present[static_cast<int>(b)] = false;
    const HumanoidSkeleton h = humanoid_skeleton(present, at);
    EXPECT_EQ(h.rig.node[neck], h.node[static_cast<int>(HumanoidBone::head)]) << "no neck: the head's base";
    EXPECT_EQ(h.rig.node[chest], h.node[static_cast<int>(HumanoidBone::spine)]) << "the arms hang from the spine";
    EXPECT_EQ(h.skeleton.nodes[static_cast<std::size_t>(h.rig.node[ltoes])].name, "LeftToesEnd");
    EXPECT_EQ(h.skeleton.nodes[static_cast<std::size_t>(h.rig.node[lfingers])].name, "LeftHandEnd");
}

// ---- the frame clock ----

TEST(FrameClock, WithoutTheSendersClockFramesAreCountedWhateverTheirArrival) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> delay(0, 3);  // up to three periods late
    const double period_ns = 1e9 / 60;
    drivers::FrameClock clock(60);
    std::int64_t held = 0;
    for (int i = 0; i < 2000; ++i) {
        // A receiver held up now and then reads a burst of delayed frames.
        if (i % 50 == 0) held = static_cast<std::int64_t>(delay(rng) * period_ns);
        const auto arrival = static_cast<std::int64_t>(5e9 + i * period_ns) + held;
        ASSERT_EQ(clock.number(arrival, std::nan("")), i);
    }
    EXPECT_EQ(clock.lost(), 0);
}

TEST(FrameClock, TheSendersClockNumbersReorderedFramesLate) {
    drivers::FrameClock clock(120);
    EXPECT_EQ(clock.number(0, 10.0), 0);
    EXPECT_EQ(clock.number(1, 10.0 + 2 / 120.0), 2);
    EXPECT_EQ(clock.number(2, 10.0 + 1 / 120.0), -1) << "it came after a newer one";
    EXPECT_EQ(clock.number(3, 10.0 + 3 / 120.0), 3);
    EXPECT_EQ(clock.late(), 1);
    EXPECT_EQ(clock.lost(), 1);
    // A sender that restarts its clock goes on from the next number.
    EXPECT_EQ(clock.number(4, 0.0), 4);
}

// ---- loopback: a sim performer and real clips, sent and received ----

Motion sim_motion(std::uint64_t seed, double seconds) {
    return sim::make_session(sim::spec_for_duration(sim::all_actions(), seconds, seed)).motion;
}

sim::VmcPerformer performer_of(const Motion& m) {
    const RigMap rig = map_rig(m.skeleton, m.path);
    return sim::VmcPerformer(m, rig, is_z_up(m, rig, UpAxis::automatic));
}

// A VMC source on a free loopback port, a performer sent into it on a thread, and the
// source's set-up done (its first frames have come).
struct VmcSending {
    drivers::VmcSource source;
    std::jthread sender;
    VmcSending(const sim::VmcPerformer& performer, const sim::SendOptions& send) : source(free_port()) {
        sender = std::jthread([&performer, send, port = source.port()](std::stop_token stop) {
            sim::send_vmc(performer, "127.0.0.1", port, send, stop);
        });
        source.wait_for_sender({});
    }
    static drivers::VmcOptions free_port() {
        drivers::VmcOptions o;
        o.port = 0;
        return o;
    }
};

sim::SendOptions at_speed(double speed) {
    sim::SendOptions send;
    send.speed = speed;
    return send;
}

// The motion sent as a VMC performer (8x real time) into a VMC source.
std::pair<stream::StreamSetup, std::vector<stream::SkeletonFrame>> through_vmc(const Motion& m) {
    const sim::VmcPerformer performer = performer_of(m);
    VmcSending vmc(performer, at_speed(8));
    auto frames = capture(vmc.source, static_cast<std::size_t>(m.frames));
    return {vmc.source.setup(), std::move(frames)};
}

// Largest distance of a received joint from the file's, over every frame, in body
// heights (the head top excepted: a humanoid rig has no bone for it and extrapolates).
double largest_joint_error(const Motion& m, const stream::StreamSetup& s,
                           const std::vector<stream::SkeletonFrame>& got) {
    const RigMap rig = map_rig(m.skeleton, m.path);
    const Poses want = compute_poses(m, rig);
    const float height = want.frame(0)[head].y - std::min(want.frame(0)[lankle].y, want.frame(0)[rankle].y);
    // The sender scales to metres; compare in the file's units.
    const Pose first = joints_of(s, got.at(0));
    const float scale = (want.frame(0)[neck].y - want.frame(0)[root].y) / (first[neck].y - first[root].y);
    double worst = 0;
    std::size_t worst_joint = 0;
    std::int64_t worst_frame = 0;
    for (const auto& f : got) {
        const Pose p = joints_of(s, f);
        const Vec3* w = want.frame(static_cast<int>(f.index));
        for (std::size_t j = 0; j < kJointCount; ++j) {
            if (j == headtop) continue;
            const Vec3 d = (p[j] - p[root]) * scale - (w[j] - w[root]);
            if (norm(d) / height > worst) worst = norm(d) / height, worst_joint = j, worst_frame = f.index;
        }
    }
    std::printf("%s: largest error %.5f body heights at %s, frame %lld\n", m.path.c_str(), worst,
                std::string(kJointNames[worst_joint]).c_str(), static_cast<long long>(worst_frame));
    return worst;
}

TEST(VmcLoopback, ASimPerformersJointsArriveAsTheFileHasThem) {
    const Motion m = sim_motion(11, 8);
    const auto [setup, frames] = through_vmc(m);
    ASSERT_EQ(static_cast<int>(frames.size()), m.frames);
    for (std::size_t i = 0; i < frames.size(); ++i) ASSERT_EQ(frames[i].index, static_cast<std::int64_t>(i));
    EXPECT_EQ(setup.fps, m.fps) << "measured from the sender's clock";
    EXPECT_LT(largest_joint_error(m, setup, frames), 1e-3) << "the toe tip only moves when the toes bend";
}

TEST(VmcLoopback, RealClipsArriveWithinAFewMillimetresPerMetre) {
    KINEDEX_REQUIRE_DATA();
    // An HDM05 ASF/AMC rig and a CMU one: where the humanoid rig collapses a chain (toe
    // base to toe tip, the neck's two bones, the forearm's two, the lower back that Spine
    // stands halfway up), the distance between its ends changes as it bends, which fixed
    // bone offsets cannot follow; docs/design.md has the figures.
    for (const std::string clip : {"/hdm05/train/6/HDM_bd_kickLFront1Reps_001_120.amc", "/cmu/131_01.bvh"}) {
        if (!std::filesystem::exists(data_dir() + clip)) continue;
        LoadOptions lo;
        const Motion m = read_motion(data_dir() + clip, lo);
        const auto [setup, frames] = through_vmc(m);
        ASSERT_EQ(static_cast<int>(frames.size()), m.frames) << clip;
        EXPECT_LT(largest_joint_error(m, setup, frames), 0.035) << clip;
    }
}

// The pipeline's fires for a live source, stopped once `wait` returned (the sender ended)
// and the source has read all it was sent (the pipeline then drains what it pushed).
std::vector<Fire> live_fires(const std::vector<Pattern>& ps, stream::Source& source,
                             const std::function<void()>& wait) {
    CaptureSink sink;
    stream::Pipeline pipeline(ps, {&sink});
    std::stop_source stop;
    std::jthread stopper([&] {
        wait();
        EXPECT_TRUE(wait_until_read(::getpid())) << "the source left data unread for 20 s";
        stop.request_stop();
    });
    const stream::Summary s = pipeline.run(source, stop.get_token());
    EXPECT_EQ(s.dropped, 0);
    sort_fires(sink.fired);
    return sink.fired;
}

// Every fire of `want` has one of the same pattern in `got` within `frames`, and back.
void expect_same_fires(const std::vector<Fire>& want, const std::vector<Fire>& got, int frames) {
    auto covered = [frames](const std::vector<Fire>& a, const std::vector<Fire>& b) {
        int missing = 0;
        for (const Fire& f : a)
            missing += std::none_of(b.begin(), b.end(), [&](const Fire& g) {
                return g.first == f.first && std::abs(g.second - f.second) <= frames;
            });
        return missing;
    };
    EXPECT_EQ(covered(want, got), 0) << "fires missing";
    EXPECT_EQ(covered(got, want), 0) << "fires extra";
    EXPECT_GT(want.size(), 3u);
}

TEST(VmcLoopback, ASentSessionFiresWhatItsReplayFires) {
    const Motion m = sim_motion(21, 30);
    const std::vector<Fire> want = replay_fires(sim_patterns(), m);
    const sim::VmcPerformer performer = performer_of(m);
    VmcSending vmc(performer, at_speed(4));
    const std::vector<Fire> got = live_fires(sim_patterns(), vmc.source, [&] { vmc.sender.join(); });
    expect_same_fires(want, got, 1);
}

// The source numbers frames by the sender's clock or, without one, counts them; either way
// a jittered 60 Hz stream (its rate measured from the clock or the arrivals) gives the
// triggers of its replay at 60 Hz (docs/design.md, "Live input").
TEST(VmcLoopback, AJitteredSixtyHertzStreamFiresWhatItsReplayFires) {
    sim::SessionSpec spec = sim::spec_for_duration(sim::all_actions(), 20, 61);
    spec.fps = 60;
    const Motion m = sim::make_session(spec).motion;
    ASSERT_EQ(m.fps, 60);
    const std::vector<Fire> want = replay_fires(sim_patterns(), m);
    const sim::VmcPerformer performer = performer_of(m);
    for (bool clock : {false, true}) {
        sim::SendOptions send = at_speed(clock ? 4 : 1);  // without a clock the arrivals are all there is: real time
        send.jitter_ms = clock ? 2 : 7;
        send.send_time = clock;
        send.seed = 3;
        VmcSending vmc(performer, send);
        EXPECT_EQ(vmc.source.setup().fps, 60) << (clock ? "from the sender's clock" : "from the arrivals");
        const std::vector<Fire> got = live_fires(sim_patterns(), vmc.source, [&] { vmc.sender.join(); });
        expect_same_fires(want, got, 1);
        const auto counters = vmc.source.counters();
        for (const auto& [name, value] : counters) {
            if (name == "lost" || name == "late") {
                EXPECT_EQ(value, 0) << name << (clock ? " (clock)" : " (arrivals)");
            }
        }
    }
}

TEST(VmcSource, EventsTellConnectedMalformedSilentAndResumed) {
    drivers::VmcOptions o;
    o.port = 0;
    o.fps = 60;
    drivers::VmcSource source(o);
    std::mutex mutex;
    std::vector<std::string> kinds;
    source.on_event([&](const stream::SourceEvent& e) {
        std::lock_guard lock(mutex);
        kinds.push_back(e.kind);
    });
    sim::UdpSender sender("127.0.0.1", source.port());
    auto send_frame = [&](int i) {
        for (const auto& p : sim::vmc_frame_packets(unity_t_pose(), i / 60.0, false)) sender.send(p);
    };
    send_frame(0);
    source.wait_for_sender({});
    CapturePort port;
    std::stop_source stop;
    std::jthread runner([&] { source.run(port, stop.get_token()); });
    send_frame(1);
    sender.send({'#', 'b', 'u', 'n'});    // not OSC
    std::this_thread::sleep_for(1500ms);  // silent
    send_frame(2);
    std::this_thread::sleep_for(100ms);
    stop.request_stop();
    runner.join();
    const std::vector<std::string> want = {"connected", "malformed", "silent", "resumed"};
    EXPECT_EQ(kinds, want);
    EXPECT_EQ(port.size(), 3u);
}

// ---- Axis ----

struct Channels final : drivers::AxisDecoder::Listener {
    std::vector<std::vector<float>> frames;
    std::vector<std::int64_t> sequences;
    int width = 0;
    void frame(const float* c, std::int64_t sequence) override {
        frames.emplace_back(c, c + width);
        sequences.push_back(sequence);
    }
};

Motion axis_bvh() {
    // The real Axis Neuron file when the data is there (59 joints, YXZ, 125 fps), else a sim session.
    const std::string real = data_dir() + "/bvh-zoo/GoldNotch__AxisNeuronFakeServer/test.TRIMMED-1000of2156frames.bvh";
    if (!data_dir().empty() && std::filesystem::exists(real)) return read_motion(real, {});
    return sim_motion(31, 10);
}

TEST(AxisDecoder, BothFormsInAnySplitGiveTheFilesChannels) {
    const Motion m = axis_bvh();
    for (sim::AxisFormat format : {sim::AxisFormat::binary, sim::AxisFormat::string}) {
        std::vector<std::uint8_t> stream;
        for (int i = 0; i < 5; ++i) {
            auto p = sim::axis_frame_packet(m, i, static_cast<std::uint32_t>(i), format);
            stream.insert(stream.end(), p.begin(), p.end());
            if (i == 2) stream.insert(stream.end(), {'x', 0x00, 0xFF, 0x13, '\n'});  // garbage between frames
        }
        for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
            Channels got;
            got.width = m.skeleton.channel_count;
            const auto first = m.frame_values(0);
            drivers::AxisDecoder decoder(m.skeleton, {first.begin(), first.end()}, got);
            for (std::size_t at = 0; at < stream.size(); at += chunk)
                decoder.feed({stream.data() + at, std::min(chunk, stream.size() - at)});
            ASSERT_EQ(got.frames.size(), 5u) << chunk;
            for (int i = 0; i < 5; ++i)
                for (int c = 0; c < m.skeleton.channel_count; ++c)
                    ASSERT_NEAR(got.frames[i][c], m.frame(i)[c], 2e-5f) << "frame " << i << " channel " << c;
            EXPECT_EQ(decoder.counters().garbage_bytes, 4) << "the newline is white space";
            EXPECT_EQ(got.sequences[3], format == sim::AxisFormat::binary ? 3 : -1);
        }
    }
}

TEST(AxisDecoder, AWrongValueCountIsCountedNotRead) {
    const Motion m = axis_bvh();
    Channels got;
    got.width = m.skeleton.channel_count;
    drivers::AxisDecoder decoder(m.skeleton, {}, got);
    const std::string text = "0 Avatar00 1 2 3 ||\n";
    decoder.feed({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
    EXPECT_EQ(got.frames.size(), 0u);
    EXPECT_EQ(decoder.counters().wrong_counts, 1);
    // Named, with the counts the skeleton would take (the file's channels, six per joint, or
    // the root's position and three per joint), at the frame's first byte.
    int joints = 0;
    for (const SkeletonNode& n : m.skeleton.nodes) joints += !n.end_site;
    EXPECT_STREQ(decoder.last_fault().reason(), drivers::kAxisWrongCount);
    EXPECT_EQ(decoder.last_fault().offset(), 0u);
    EXPECT_EQ(decoder.last_wrong_count(), 3);
    EXPECT_EQ(decoder.file_values(), m.skeleton.channel_count);
    EXPECT_EQ(decoder.values_with_displacement(), 6 * joints);
    EXPECT_EQ(decoder.values_without_displacement(), 3 + 3 * joints);
}

// Each refusal names what was wrong at its byte of the stream, whatever the feeds' split:
// garbage, then a frame of a wrong count, then a value that is not a number.
TEST(AxisDecoder, ARefusalIsNamedAtItsByteOfTheStream) {
    const Motion m = axis_bvh();
    const std::string junk = "x!", wrong = "0 Avatar00 1 2 3 ||", bad = "0 Avatar00 1 abc 3 ||";
    const std::string stream = junk + wrong + bad;
    for (std::size_t chunk : {std::size_t{1}, std::size_t{5}, stream.size()}) {
        Channels got;
        got.width = m.skeleton.channel_count;
        drivers::AxisDecoder decoder(m.skeleton, {}, got);
        std::vector<std::pair<std::string, std::size_t>> seen;  // each new fault after a feed
        for (std::size_t at = 0; at < stream.size(); at += chunk) {
            decoder.feed(
                {reinterpret_cast<const std::uint8_t*>(stream.data()) + at, std::min(chunk, stream.size() - at)});
            const Fault& f = decoder.last_fault();
            if (f && (seen.empty() || seen.back() != std::pair<std::string, std::size_t>(f.reason(), f.offset())))
                seen.emplace_back(f.reason(), f.offset());
        }
        ASSERT_FALSE(seen.empty());
        EXPECT_EQ(seen.back(), std::make_pair(std::string("a value that is not a number"),
                                              junk.size() + wrong.size() + bad.find("abc")))
            << chunk;
        if (chunk < wrong.size()) {  // the feeds ended between the refusals: each was seen
            EXPECT_EQ(seen.front().first, "bytes that begin no frame of either form") << chunk;
            EXPECT_LT(seen.front().second, junk.size()) << chunk;
            EXPECT_NE(
                std::find(seen.begin(), seen.end(), std::make_pair(std::string(drivers::kAxisWrongCount), junk.size())),
                seen.end())
                << chunk;
        }
        EXPECT_EQ(decoder.counters().wrong_counts, 1);
        EXPECT_EQ(decoder.counters().bad_values, 1);
        EXPECT_EQ(decoder.counters().garbage_bytes, 2);
        EXPECT_EQ(decoder.last_wrong_count(), 3);
    }
}

TEST(AxisLoopback, ABroadcastOverTcpFiresWhatTheReplayFires) {
    const Motion m = sim_motion(41, 30);
    const std::vector<Fire> want = replay_fires(sim_patterns(), m);
    std::promise<int> bound;
    sim::AxisSendOptions send;
    send.speed = 4;
    std::jthread server([&](std::stop_token stop) {
        sim::serve_axis_tcp(m, "127.0.0.1", 0, send, stop, [&](int port) { bound.set_value(port); });
    });
    drivers::AxisOptions o;
    o.port = bound.get_future().get();
    o.skeleton = m;
    drivers::AxisSource source(o, {});
    const std::vector<Fire> got = live_fires(sim_patterns(), source, [&] { server.join(); });
    expect_same_fires(want, got, 0);
}

TEST(AxisSource, AServerThatSendsGarbageAndStallsIsCountedAndStopped) {
    const Motion m = sim_motion(41, 2);
    // A TCP server that sends a frame, garbage, then nothing, holding the connection.
    const int server = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ASSERT_EQ(::listen(server, 1), 0);
    socklen_t len = sizeof addr;
    ::getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
    std::jthread peer([&](std::stop_token stop) {
        const int client = ::accept(server, nullptr, nullptr);
        auto frame = sim::axis_frame_packet(m, 0, 0, sim::AxisFormat::binary);
        const std::string junk = "GET / HTTP/1.1\r\n\r\n\xff\xdd\x01";
        frame.insert(frame.end(), junk.begin(), junk.end());
        ::send(client, frame.data(), frame.size(), MSG_NOSIGNAL);
        while (!stop.stop_requested()) std::this_thread::sleep_for(10ms);
        ::close(client);
    });
    drivers::AxisOptions o;
    o.port = ntohs(addr.sin_port);
    o.skeleton = m;
    drivers::AxisSource source(o, {});
    std::vector<std::string> kinds;
    std::string malformed;
    std::mutex mutex;
    source.on_event([&](const stream::SourceEvent& e) {
        std::lock_guard lock(mutex);
        kinds.push_back(e.kind);
        if (e.kind == "malformed") malformed = e.detail;
    });
    const auto frames = capture(source, 2, 1500ms);  // the second never comes; then a stop
    // That it returned at all is the check: a source that ignored the stop would hang
    // (ctest's timeout), not be slow.
    EXPECT_EQ(frames.size(), 1u);
    const std::vector<std::string> want = {"connected", "malformed", "silent"};
    EXPECT_EQ(kinds, want);
    EXPECT_NE(malformed.find("; the last: bytes that begin no frame of either form at byte "), std::string::npos)
        << malformed;
    const auto counters = source.counters();
    // "GET / HTTP/" is garbage; "1.1..." could begin a string frame, so it waits for "||".
    EXPECT_EQ(
        std::find_if(counters.begin(), counters.end(), [](auto& c) { return c.first == "garbage_bytes"; })->second, 9);
    peer.request_stop();
    peer.join();
    ::close(server);
}

// ---- recording ----

TEST(Recorder, ARecordedStreamReadsBackAsTheSameJoints) {
    const Motion m = sim_motion(51, 4);
    const auto [setup, frames] = through_vmc(m);
    stream::Recorder recorder(setup);
    for (auto f : frames)
        if (f.index % 50 != 7) recorder.push_wait(f);  // a few frames lost on the way
    const Motion rec = parse_bvh("rec.bvh", format_bvh(recorder.motion("rec.bvh")));
    ASSERT_EQ(rec.frames, m.frames) << "a lost frame repeats the one before: the rate holds";
    const RigMap rig = map_rig(rec.skeleton, rec.path);
    const Poses back = compute_poses(rec, rig, UpAxis::y);
    for (std::size_t i = 0; i < frames.size(); i += 37) {
        const Pose want = joints_of(setup, frames[i].index % 50 == 7 ? frames[i - 1] : frames[i]);
        for (std::size_t j = 0; j < kJointCount; ++j)
            ASSERT_LT(norm(back.frame(static_cast<int>(i))[j] - want[j]), 1e-4f) << "frame " << i << " joint " << j;
    }
}

}  // namespace
}  // namespace kinedex::test
