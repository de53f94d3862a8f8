// VMC as other senders lay it out, in OSC packets written by hand (tests/live_fixtures):
// Virtual Motion Capture's torn frames (ExternalSender.cs, v0.61b4: bundles of 13 bones,
// the rest nested in a root bundle, the clock last), a sender missing bones, whole numbers
// typed as integers (node-osc), and arguments past those a message needs (docs/devices.md).
#include <chrono>
#include <cmath>
#include <future>
#include <thread>

#include "kinedex/core/runtime/humanoid_rig.hpp"
#include "kinedex/drivers/vmc_decoder.hpp"
#include "kinedex/drivers/vmc_source.hpp"
#include "kinedex/sim/udp_sender.hpp"
#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using namespace std::chrono_literals;

// Unity's HumanBodyBones, in the enum's order (ExternalSender.cs sends in this order).
const std::vector<std::string>& human_body_bones() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n = {"Hips",         "LeftUpperLeg",  "RightUpperLeg", "LeftLowerLeg", "RightLowerLeg",
                                      "LeftFoot",     "RightFoot",     "Spine",         "Chest",        "Neck",
                                      "Head",         "LeftShoulder",  "RightShoulder", "LeftUpperArm", "RightUpperArm",
                                      "LeftLowerArm", "RightLowerArm", "LeftHand",      "RightHand",    "LeftToes",
                                      "RightToes",    "LeftEye",       "RightEye",      "Jaw"};
        for (const char* side : {"Left", "Right"})
            for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Little"})
                for (const char* part : {"Proximal", "Intermediate", "Distal"})
                    n.push_back(std::string(side) + finger + part);
        n.push_back("UpperChest");
        return n;
    }();
    return names;
}

// The bones an avatar of kinedex's 24 has, in HumanBodyBones order.
std::vector<std::string> humanoid_24() {
    std::vector<std::string> out;
    for (const auto& n : human_body_bones()) {
        const auto b = humanoid_bone_of(n);
        if (b && *b >= 0) out.push_back(n);
    }
    return out;
}

// Frame i's pose: the T-pose with the spine and the left arm turned by i degrees (so that
// a frame made of two frames' bones shows).
sim::VmcFramePoses turning_pose(int i) {
    sim::VmcFramePoses f = unity_t_pose();
    const float half = static_cast<float>(i) * 0.5f * static_cast<float>(M_PI / 180);
    f.bones[static_cast<int>(HumanoidBone::spine)].q = {0, std::sin(half), 0, std::cos(half)};
    f.bones[static_cast<int>(HumanoidBone::left_upper_arm)].q = {std::sin(half), 0, 0, std::cos(half)};
    return f;
}

UnityPose pose_of(const sim::VmcFramePoses& f, const std::string& name) {
    const auto b = humanoid_bone_of(name);
    if (b && *b >= 0) return f.bones[static_cast<std::size_t>(*b)];
    UnityPose other;  // a bone the 24 joints do not need (fingers, eyes, jaw)
    other.p = {0, 0.03f, 0};
    return other;
}

// One frame as Virtual Motion Capture's ExternalSender.SendPerFrame (v0.61b4) sends it:
// the bones in HumanBodyBones order, a bundle sent whenever 13 are in it (cnt >
// PACKET_DIV_BONE = 12), the blend shapes' bundle on its own, then the root bundle:
// Root/Pos (with v2.1's scale and offset), the rest of the bones nested (an empty bundle
// when none is left), the camera, OK (four integers) and the clock last.
std::vector<std::vector<std::uint8_t>> torn_frame(const sim::VmcFramePoses& f, float t,
                                                  const std::vector<std::string>& bones) {
    std::vector<std::vector<std::uint8_t>> datagrams, rest;
    for (const auto& name : bones) {
        rest.push_back(vmc_bone(name, pose_of(f, name)));
        if (rest.size() > 12) datagrams.push_back(osc_bundle(rest)), rest.clear();
    }
    datagrams.push_back(osc_bundle(
        {osc_message("/VMC/Ext/Blend/Val", {std::string("Joy"), 0.0f}), osc_message("/VMC/Ext/Blend/Apply", {})}));
    const UnityPose& r = f.root;
    datagrams.push_back(osc_bundle({
        osc_message("/VMC/Ext/Root/Pos", {std::string("root"), r.p[0], r.p[1], r.p[2], r.q[0], r.q[1], r.q[2], r.q[3],
                                          1.0f, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f}),
        osc_bundle(rest),
        osc_message("/VMC/Ext/Cam", {std::string("Camera"), 0.0f, 1.5f, -2.0f, 0.0f, 0.0f, 0.0f, 1.0f, 60.0f}),
        osc_message("/VMC/Ext/OK", {std::int32_t{1}, std::int32_t{3}, std::int32_t{0}, std::int32_t{1}}),
        osc_message("/VMC/Ext/T", {t}),
    }));
    return datagrams;
}

struct Frames final : drivers::VmcDecoder::Listener {
    std::vector<drivers::VmcFrame> got;
    void frame(const drivers::VmcFrame& f) override { got.push_back(f); }
};

bool same_pose(const UnityPose& a, const UnityPose& b) {
    for (int k = 0; k < 4; ++k)
        if (std::fabs(a.q[k] - b.q[k]) > 1e-5f) return false;
    return true;
}

TEST(VmcLayouts, VirtualMotionCapturesTornFramesAreOneFrameEach) {
    // 55 bones: four bundles of 13 and 3 nested; 24: one bundle of 13 and 11 nested.
    for (const std::vector<std::string>& bones : {human_body_bones(), humanoid_24()}) {
        Frames frames;
        drivers::VmcDecoder decoder(frames);
        Fault fault;
        for (int i = 0; i < 120; ++i)
            for (const auto& d : torn_frame(turning_pose(i), 5.0f + static_cast<float>(i) / 120, bones))
                ASSERT_FALSE((fault = decoder.feed(d)).failed()) << fault.reason() << " at byte " << fault.offset();
        ASSERT_EQ(frames.got.size(), 120u) << bones.size() << " bones";
        for (int i = 0; i < 120; ++i) {
            const drivers::VmcFrame& f = frames.got[static_cast<std::size_t>(i)];
            ASSERT_TRUE(f.has_time);
            ASSERT_NEAR(f.sender_time, 5.0 + i / 120.0, 1e-4) << "frame " << i;
            const sim::VmcFramePoses want = turning_pose(i);
            for (HumanoidBone b : {HumanoidBone::spine, HumanoidBone::left_upper_arm})
                ASSERT_TRUE(same_pose(f.bones[static_cast<int>(b)], want.bones[static_cast<int>(b)]))
                    << "frame " << i << ": bone " << kHumanoidBones[static_cast<int>(b)].name << " of another frame";
        }
        EXPECT_EQ(decoder.counters().wrong_arguments, 0);
        EXPECT_EQ(decoder.counters().incomplete_frames, 0);
    }
}

TEST(VmcLayouts, TornFramesOverLoopbackComeAtTheSendersRateNoneLost) {
    drivers::VmcOptions o;
    o.port = 0;  // the rate measured from the sender's clock
    drivers::VmcSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    constexpr int kFrames = 240;
    std::jthread send([&] {
        for (int i = 0; i < kFrames; ++i) {
            for (const auto& d : torn_frame(turning_pose(i), 5.0f + static_cast<float>(i) / 120, human_body_bones()))
                sender.send(d);
            std::this_thread::sleep_for(2ms);  // four times real time: the clock, not the arrivals, sets the rate
        }
    });
    source.wait_for_sender({});
    EXPECT_EQ(source.setup().fps, 120);
    const auto frames = capture(source, kFrames, 5s);
    ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
    for (int i = 0; i < kFrames; ++i) ASSERT_EQ(frames[static_cast<std::size_t>(i)].index, i);
    EXPECT_EQ(counter(source, "lost"), 0);
    EXPECT_EQ(counter(source, "late"), 0);
    EXPECT_EQ(counter(source, "frames"), kFrames);
}

TEST(VmcLayouts, ASenderMissingBonesIsNamedWithinASecond) {
    std::vector<std::string> bones;
    for (const auto& n : humanoid_24())
        if (n != "Head" && n != "LeftHand") bones.push_back(n);
    drivers::VmcOptions o;
    o.port = 0;
    std::promise<std::string> told;
    o.notice = [&told](const std::string& line) { told.set_value(line); };
    drivers::VmcSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    const auto first_sent = std::chrono::steady_clock::now();
    std::stop_source stop;
    std::jthread send([&](std::stop_token halt) {
        for (int i = 0; !halt.stop_requested(); ++i) {
            for (const auto& d : torn_frame(turning_pose(i), static_cast<float>(i) / 60, bones)) sender.send(d);
            std::this_thread::sleep_for(16ms);
        }
    });
    std::string error;
    std::jthread waiter([&] {
        try {
            source.wait_for_sender(stop.get_token());
        } catch (const Error& e) {
            error = e.what();
        }
    });
    auto notice = told.get_future();
    ASSERT_EQ(notice.wait_for(3s), std::future_status::ready) << "nothing said";
    const auto said_after = std::chrono::steady_clock::now() - first_sent;
    const std::string line = notice.get();
    EXPECT_LT(said_after, 1s);
    EXPECT_NE(line.find("lack ones the 24 standard joints need: Head, LeftHand"), std::string::npos) << line;
    stop.request_stop();
    waiter.join();
    EXPECT_NE(error.find("Head, LeftHand"), std::string::npos) << error;
    EXPECT_EQ(error.find("is the sender's VMC output on"), std::string::npos) << "packets came: " << error;
}

TEST(VmcLayouts, WholeNumbersTypedAsIntegersAreRead) {
    // node-osc types a whole number as 'i': 0 and 1 of a rotation, a clock in whole seconds.
    Frames frames;
    drivers::VmcDecoder decoder(frames);
    const sim::VmcFramePoses pose = unity_t_pose();
    auto number = [](float v) -> OscArgument {
        if (v == std::floor(v)) return static_cast<std::int32_t>(v);
        return v;
    };
    for (int i = 0; i < 3; ++i) {
        std::vector<std::vector<std::uint8_t>> elements = {osc_message("/VMC/Ext/T", {std::int32_t{i}})};
        for (const auto& name : humanoid_24()) {
            const UnityPose p = pose_of(pose, name);
            std::vector<OscArgument> args = {name};
            for (float v : p.p) args.push_back(number(v));
            for (float v : p.q) args.push_back(number(v));
            elements.push_back(osc_message("/VMC/Ext/Bone/Pos", args));
        }
        decoder.feed(osc_bundle(elements));
    }
    ASSERT_EQ(frames.got.size(), 3u);
    EXPECT_EQ(decoder.counters().wrong_arguments, 0);
    EXPECT_EQ(frames.got[2].sender_time, 2.0);
    const UnityPose& hips = frames.got[2].bones[static_cast<int>(HumanoidBone::hips)];
    EXPECT_EQ(hips.p[1], 1.0f) << "an integer 1";
    EXPECT_EQ(hips.q[3], 1.0f);
    EXPECT_FLOAT_EQ(frames.got[2].bones[static_cast<int>(HumanoidBone::left_upper_arm)].p[0], -0.12f);
}

TEST(VmcLayouts, ArgumentsPastThoseNeededAreIgnoredTooFewAreNot) {
    Frames frames;
    drivers::VmcDecoder decoder(frames);
    const sim::VmcFramePoses pose = unity_t_pose();
    std::vector<std::vector<std::uint8_t>> elements = {
        osc_message("/VMC/Ext/T", {1.5f, std::string("extra")}),
        // Root/Pos with 9 floats: 7 and two more (neither v2.0's 7 nor v2.1's 13).
        osc_message("/VMC/Ext/Root/Pos", {std::string("root"), 0.5f, 0.0f, 0.25f, 0.0f, 0.0f, 0.0f, 1.0f, 7.0f, 8.0f}),
    };
    for (const auto& name : humanoid_24()) {
        const UnityPose p = pose_of(pose, name);
        elements.push_back(osc_message("/VMC/Ext/Bone/Pos", {name, p.p[0], p.p[1], p.p[2], p.q[0], p.q[1], p.q[2],
                                                             p.q[3], 9.0f, std::string("note")}));
    }
    elements.push_back(osc_message("/VMC/Ext/Bone/Pos", {std::string("Hips"), 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f}));
    elements.push_back(
        osc_message("/VMC/Ext/Bone/Pos", {std::string("Hips"), 0.0f, std::string("1"), 0.0f, 0.0f, 0.0f, 0.0f, 1.0f}));
    decoder.feed(osc_bundle(elements));
    ASSERT_EQ(frames.got.size(), 1u);
    EXPECT_TRUE(frames.got[0].has_root);
    EXPECT_EQ(frames.got[0].root.p[0], 0.5f);
    EXPECT_EQ(frames.got[0].sender_time, 1.5);
    EXPECT_EQ(decoder.counters().wrong_arguments, 2) << "six numbers; a string for a number";
}

}  // namespace
}  // namespace kinedex::test
