// Rokoko Studio's live stream (JSON v3): the decoder against datagrams written by hand
// after Rokoko's own receivers (the Unity plugin's JsonLiveSerializerV3.cs and Actor.cs,
// the Blender plugin's live_data_manager.py and animation_lists.py): the layout, Studio's
// T-pose as the rest pose, Unity's left-handed axes turned right-handed with the left kept
// on the left, several actors, faults counted and named; the source over loopback.
#include <sys/socket.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>

#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"
#include "kinedex/drivers/rokoko_decoder.hpp"
#include "kinedex/drivers/rokoko_source.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/rokoko_performer.hpp"
#include "kinedex/sim/udp_sender.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/live_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;
using B = HumanoidBone;

// ---- datagrams written by hand ----

struct Joint {
    const char* name;
    float x, y, z;         // Unity's axes: the body faces +Z, its left at -X
    float qw, qx, qy, qz;  // Studio's T-pose rotation as the Blender plugin lists it (w, x, y, z)
};
// An actor in Studio's T-pose, its hips 1 m up.
const std::vector<Joint> kTPose = {
    {"hip", 0, 1.0f, 0, -1, 0, 0, 0},
    {"spine", 0, 1.1f, 0, 0, 0, 0, -1},
    {"chest", 0, 1.3f, 0, 0, 0, 0, -1},
    {"neck", 0, 1.5f, 0, 0, 0, 0, -1},
    {"head", 0, 1.6f, 0, 0, 0, 0, -1},
    {"leftShoulder", -0.05f, 1.45f, 0, -0.70711f, 0, 0, 0.70711f},
    {"leftUpperArm", -0.2f, 1.45f, 0, -0.5f, -0.5f, -0.5f, 0.5f},
    {"leftLowerArm", -0.5f, 1.45f, 0, -0.5f, -0.5f, -0.5f, 0.5f},
    {"leftHand", -0.75f, 1.45f, 0, -0.5f, -0.5f, -0.5f, 0.5f},
    {"rightShoulder", 0.05f, 1.45f, 0, 0.70711f, 0, 0, 0.70711f},
    {"rightUpperArm", 0.2f, 1.45f, 0, 0.5f, 0.5f, -0.5f, 0.5f},
    {"rightLowerArm", 0.5f, 1.45f, 0, 0.5f, 0.5f, -0.5f, 0.5f},
    {"rightHand", 0.75f, 1.45f, 0, 0.5f, 0.5f, -0.5f, 0.5f},
    {"leftUpLeg", -0.1f, 0.95f, 0, 0.70711f, 0, 0.70711f, 0},
    {"leftLeg", -0.1f, 0.5f, 0, 0.70711f, 0, 0.70711f, 0},
    {"leftFoot", -0.1f, 0.08f, 0, 0, 0, 0.70711f, -0.70711f},
    {"leftToe", -0.1f, 0.02f, 0.15f, 0, 0, 0.70711f, -0.70711f},
    {"rightUpLeg", 0.1f, 0.95f, 0, 0.70711f, 0, -0.70711f, 0},
    {"rightLeg", 0.1f, 0.5f, 0, 0.70711f, 0, -0.70711f, 0},
    {"rightFoot", 0.1f, 0.08f, 0, 0, 0, -0.70711f, 0.70711f},
    {"rightToe", 0.1f, 0.02f, 0.15f, 0, 0, -0.70711f, 0.70711f},
    // A finger joint the decoder reads past.
    {"leftThumbProximal", -0.8f, 1.45f, 0.03f, -0.0923f, -0.56098f, -0.70106f, 0.43046f},
};

std::string number(float v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", static_cast<double>(v));
    return b;
}
// Appended piece by piece (GCC 12 warns falsely on chains of `"..." + std::string`).
void append(std::string& out, std::initializer_list<std::string_view> pieces) {
    for (std::string_view p : pieces) out.append(p);
}
std::string joint_json(const Joint& j) {
    std::string out;
    append(out, {"\"", j.name, "\":{\"position\":{\"x\":", number(j.x), ",\"y\":", number(j.y), ",\"z\":", number(j.z),
                 "},\"rotation\":{\"x\":", number(j.qx), ",\"y\":", number(j.qy), ",\"z\":", number(j.qz),
                 ",\"w\":", number(j.qw), "}}"});
    return out;
}
std::string actor_json(const std::string& name, const std::vector<Joint>& joints, float dx = 0) {
    std::string body;
    for (Joint j : joints) {
        j.x += dx;
        if (!body.empty()) body.push_back(',');
        body.append(joint_json(j));
    }
    std::string out;
    append(out, {"{\"name\":\"", name,
                 "\",\"color\":[255,0,0],\"meta\":{\"hasGloves\":false,\"hasLeftGlove\":false,"
                 "\"hasRightGlove\":false,\"hasBody\":true,\"hasFace\":true},\"dimensions\":{\"totalHeight\":1.8,"
                 "\"hipHeight\":1.0},\"body\":{",
                 body, "},\"face\":{\"faceId\":\"f\",\"jawOpen\":0.25}}"});
    return out;
}
std::string datagram_json(const std::vector<std::string>& actors, double timestamp = 12.5, double fps = 60) {
    std::string list;
    for (const auto& a : actors) {
        if (!list.empty()) list.push_back(',');
        list.append(a);
    }
    std::string out;
    append(out, {"{\"version\":3,\"fps\":", number(static_cast<float>(fps)),
                 ",\"scene\":{\"timestamp\":", number(static_cast<float>(timestamp)), ",\"actors\":[", list,
                 "],\"props\":[{\"name\":\"cam\",\"color\":[0,0,0],\"type\":1,\"position\":{\"x\":0,"
                 "\"y\":0,\"z\":0},\"rotation\":{\"x\":0,\"y\":0,\"z\":0,\"w\":1}}]}}"});
    return out;
}
Bytes bytes(const std::string& s) {
    return {s.begin(), s.end()};
}

struct Poses final : drivers::RokokoDecoder::Listener {
    std::vector<drivers::RokokoPose> got;
    void pose(const drivers::RokokoPose& p) override { got.push_back(p); }
};

// Whether the datagram was taken (or read past), with its fault in `fault` when not.
bool feed(drivers::RokokoDecoder& d, const std::string& text, Fault* fault = nullptr) {
    const Fault f = d.feed(bytes(text));
    if (fault != nullptr) *fault = f;
    return !f.failed();
}

const drivers::RokokoJointPose& bone(const drivers::RokokoPose& p, B b) {
    return p.bones[static_cast<int>(b)];
}

TEST(RokokoDecoder, TheV3LayoutIsReadAsStudiosPluginsReadIt) {
    Poses poses;
    drivers::RokokoDecoder d(poses);
    ASSERT_TRUE(feed(d, datagram_json({actor_json("Jo", kTPose)}, 12.5, 60)));
    ASSERT_EQ(poses.got.size(), 1u);
    const drivers::RokokoPose& p = poses.got[0];
    EXPECT_STREQ(p.name.data(), "Jo");
    EXPECT_STREQ(d.actor(), "Jo");  // the first heard
    EXPECT_DOUBLE_EQ(p.timestamp, 12.5);
    EXPECT_DOUBLE_EQ(p.fps, 60);
    // The joints' names as the Unity plugin maps them (RokokoHelper.cs): "chest" is
    // UpperChest, "leftUpLeg" LeftUpperLeg, "leftLeg" LeftLowerLeg, "leftToe" LeftToes.
    EXPECT_FLOAT_EQ(bone(p, B::upper_chest).p[1], 1.3f);
    EXPECT_FALSE(p.present[static_cast<int>(B::chest)]);
    EXPECT_FLOAT_EQ(bone(p, B::left_upper_leg).p[1], 0.95f);
    EXPECT_FLOAT_EQ(bone(p, B::left_lower_leg).p[1], 0.5f);
    EXPECT_FLOAT_EQ(bone(p, B::left_toes).p[2], 0.15f);
    EXPECT_FLOAT_EQ(bone(p, B::left_hand).p[0], -0.75f);  // Unity's axes as sent
    // Rotations x, y, z, w as sent; Studio's T-pose rotations are the decoder's table (the
    // Unity plugin's, which the Blender plugin's, read here, agrees with up to sign).
    for (const Joint& j : kTPose) {
        const auto& names = drivers::kRokokoJointOfBone;
        const auto it = std::find_if(names.begin(), names.end(),
                                     [&](const char* n) { return n != nullptr && std::string(n) == j.name; });
        if (it == names.end()) continue;  // the finger
        const int b = static_cast<int>(it - names.begin());
        const auto& t = drivers::kRokokoTPose[b];
        const float dot = t[0] * j.qx + t[1] * j.qy + t[2] * j.qz + t[3] * j.qw;
        EXPECT_NEAR(std::fabs(dot), 1.0f, 1e-3f) << j.name;
        EXPECT_NEAR(p.bones[b].q[3], j.qw, 1e-4f) << j.name;
        EXPECT_NEAR(p.bones[b].q[0], j.qx, 1e-4f) << j.name;
    }
    EXPECT_EQ(d.counters().frames, 1);
}

TEST(RokokoDecoder, TheActorAskedForIsTakenOfSeveralAndTheFirstHeardWithout) {
    const std::string both = datagram_json({actor_json("Ann", kTPose), actor_json("Bo", kTPose, 2.0f)});
    Poses first;
    drivers::RokokoDecoder any(first);
    ASSERT_TRUE(feed(any, both));
    ASSERT_EQ(first.got.size(), 1u);
    EXPECT_STREQ(first.got[0].name.data(), "Ann");
    // Followed after: Ann stays the one when the order changes.
    ASSERT_TRUE(feed(any, datagram_json({actor_json("Bo", kTPose, 2.0f), actor_json("Ann", kTPose)})));
    EXPECT_STREQ(first.got[1].name.data(), "Ann");
    EXPECT_EQ(any.counters().other_actors, 2);

    Poses asked;
    drivers::RokokoDecoder bo(asked, "Bo");
    ASSERT_TRUE(feed(bo, both));
    ASSERT_EQ(asked.got.size(), 1u);
    EXPECT_STREQ(asked.got[0].name.data(), "Bo");
    EXPECT_FLOAT_EQ(bone(asked.got[0], B::hips).p[0], 2.0f);
    ASSERT_TRUE(feed(bo, datagram_json({actor_json("Ann", kTPose)})));
    EXPECT_EQ(asked.got.size(), 1u);
    EXPECT_EQ(bo.counters().without_actor, 1);
    // A fault in an actor not followed does not cost the followed one its pose.
    std::vector<Joint> broken = kTPose;
    broken[8].qw = 3;
    ASSERT_TRUE(feed(bo, datagram_json({actor_json("Ann", broken), actor_json("Bo", kTPose)})));
    EXPECT_EQ(asked.got.size(), 2u);
}

TEST(RokokoDecoder, FaultsAreRefusedCountedAndNamedByFieldAndOffset) {
    Poses poses;
    drivers::RokokoDecoder d(poses);
    Fault f;
    const std::string good = datagram_json({actor_json("Jo", kTPose)});

    EXPECT_FALSE(feed(d, good.substr(0, good.size() / 2), &f));
    EXPECT_EQ(d.counters().truncated, 1);
    EXPECT_EQ(f.offset(), good.size() / 2);
    EXPECT_STREQ(f.reason(), "truncated");

    EXPECT_FALSE(feed(d, std::string("{\"version\":3,]").append(good), &f));
    EXPECT_EQ(d.counters().not_json, 1);
    EXPECT_EQ(f.offset(), 13u);  // the ']'

    EXPECT_FALSE(feed(d, std::string("\x04\x22\x4d\x18", 4) + "lz4 frame", &f));
    EXPECT_EQ(d.counters().compressed, 1);
    EXPECT_NE(std::string(f.field()).find("LZ4"), std::string::npos);

    std::string v2 = good;
    v2.replace(v2.find("\"version\":3"), 11, "\"version\":2");
    EXPECT_FALSE(feed(d, v2, &f));
    EXPECT_EQ(d.counters().wrong_version, 1);
    EXPECT_STREQ(f.field(), "version");

    EXPECT_FALSE(feed(d, "{\"version\":3,\"fps\":60,\"scene\":{\"timestamp\":1}}", &f));
    EXPECT_EQ(d.counters().missing_fields, 1);
    EXPECT_STREQ(f.field(), "scene.actors");

    std::vector<Joint> no_foot = kTPose;
    no_foot.erase(no_foot.begin() + 15);  // leftFoot
    EXPECT_FALSE(feed(d, datagram_json({actor_json("Jo", no_foot)}), &f));
    EXPECT_EQ(d.counters().missing_joints, 1);
    EXPECT_STREQ(f.field(), "leftFoot");
    EXPECT_STREQ(f.reason(), "a joint missing");

    std::vector<Joint> not_unit = kTPose;
    not_unit[8].qw = 3;  // leftHand
    const std::string bad_rotation = datagram_json({actor_json("Jo", not_unit)});
    EXPECT_FALSE(feed(d, bad_rotation, &f));
    EXPECT_EQ(d.counters().bad_values, 1);
    EXPECT_STREQ(f.field(), "leftHand");
    EXPECT_NE(std::string(f.part()).find("rotation"), std::string::npos);
    EXPECT_GT(f.offset(), bad_rotation.find("\"leftHand\""));
    EXPECT_LT(f.offset(), bad_rotation.find("\"rightShoulder\""));

    std::string text_x = good;
    text_x.replace(text_x.find("\"x\":-0.2"), 8, "\"x\":\"-0.2\"");
    EXPECT_FALSE(feed(d, text_x, &f));
    EXPECT_EQ(d.counters().bad_values, 2);
    EXPECT_STREQ(f.field(), "leftUpperArm");
    EXPECT_STREQ(f.part(), "position.x");

    std::string deep = "{\"version\":3,\"junk\":";
    for (int i = 0; i < 20; ++i) deep += "[";
    EXPECT_FALSE(feed(d, deep, &f));
    EXPECT_EQ(d.counters().too_deep, 1);

    EXPECT_TRUE(d.feed(Bytes(drivers::RokokoLimits::kMaxDatagramBytes + 1, ' ')).failed());
    EXPECT_EQ(d.counters().oversized, 1);
    Bytes at_limit = bytes(good);
    at_limit.resize(drivers::RokokoLimits::kMaxDatagramBytes, ' ');  // white space after the document
    EXPECT_FALSE((f = d.feed(at_limit)).failed()) << f.reason();

    EXPECT_FALSE(feed(d, "[1,2,3]", &f));
    EXPECT_FALSE(feed(d, "", &f));
    // And after all of it, a good datagram is still a pose.
    const std::size_t before = poses.got.size();
    EXPECT_TRUE(feed(d, good));
    EXPECT_EQ(poses.got.size(), before + 1);
}

// JSON at its edges read as a strict parser reads it (nlohmann-json's SAX parser, which this
// decoder replaced, was compared with it on them and on real clips bit for bit: docs/design.md,
// "Rokoko decoded with simdjson"): "-0" is the integer 0, a number past a double's range
// is not JSON, escapes in keys and names are read, a lost quote is not JSON, not "truncated".
TEST(RokokoDecoder, JsonAtItsEdgesIsReadAsAStrictParserReadsIt) {
    const std::string good = datagram_json({actor_json("Jo", kTPose)});
    auto with = [&](const std::string& from, const std::string& to) {
        std::string t = good;
        t.replace(t.find(from), from.size(), to);
        return t;
    };
    const std::string hip_x = "\"hip\":{\"position\":{\"x\":0";
    ASSERT_NE(good.find(hip_x), std::string::npos);
    {
        Poses poses;
        drivers::RokokoDecoder d(poses);
        ASSERT_TRUE(feed(d, with(hip_x, "\"hip\":{\"position\":{\"x\":-0")));
        ASSERT_EQ(poses.got.size(), 1u);
        EXPECT_FALSE(std::signbit(bone(poses.got[0], B::hips).p[0])) << "-0 is the integer 0";
        ASSERT_TRUE(feed(d, with(hip_x, "\"hip\":{\"position\":{\"x\":-0.0")));
        EXPECT_TRUE(std::signbit(bone(poses.got[1], B::hips).p[0])) << "-0.0 is minus zero";
        ASSERT_TRUE(feed(d, with(hip_x, "\"h\\u0069p\":{\"position\":{\"x\":0")));  // "hip", escaped
        ASSERT_TRUE(feed(d, with("\"name\":\"Jo\"", "\"name\":\"J\\u006f\"")));     // "Jo", escaped
        EXPECT_EQ(poses.got.size(), 4u);
    }
    struct Refused {
        std::string datagram;
        std::int64_t drivers::RokokoCounters::*counter;
    };
    const Refused refused[] = {
        {with(hip_x, hip_x + "1e400"), &drivers::RokokoCounters::not_json},
        {with(hip_x, hip_x + "1."), &drivers::RokokoCounters::not_json},
        {with(hip_x, hip_x + "01"), &drivers::RokokoCounters::not_json},
        {with("\"name\":\"Jo\"", "\"name\":\"J\\qo\""), &drivers::RokokoCounters::not_json},
        {with("\"name\":\"Jo\"", "\"name\":\"\\ud800\""), &drivers::RokokoCounters::not_json},
        {with("\"name\":\"Jo\"", "\"name\":\"J\x01o\""), &drivers::RokokoCounters::not_json},
        {with("\"name\":\"Jo\"", "\"name\":\"J\xffo\""), &drivers::RokokoCounters::not_json},
        {with("\"hip\":", "hip\":"), &drivers::RokokoCounters::not_json},  // a quote lost
        {with("\"props\":[", "\"props\":[1,],\"p\":["), &drivers::RokokoCounters::not_json},
        {with("\"color\":[255,0,0]", "\"color\":[255,tru,0]"), &drivers::RokokoCounters::not_json},
        {good + " x", &drivers::RokokoCounters::not_json},
        {good.substr(0, good.size() - 1), &drivers::RokokoCounters::truncated},
        {good.substr(0, good.find("\"leftHand\"") + 5), &drivers::RokokoCounters::truncated},
        {"{\"version\":3,\"a\":tru", &drivers::RokokoCounters::truncated},
    };
    for (const Refused& r : refused) {
        Poses poses;
        drivers::RokokoDecoder d(poses);
        Fault f;
        EXPECT_FALSE(feed(d, r.datagram, &f)) << r.datagram;
        EXPECT_EQ(d.counters().*r.counter, 1) << f.reason() << " at " << f.offset() << ": " << r.datagram;
        EXPECT_LE(f.offset(), r.datagram.size());
    }
}

// ---- the sim sender ----

Motion sim_motion(double seconds, std::uint64_t seed) {
    return sim::make_session(sim::spec_for_duration({sim::Action::idle, sim::Action::wave}, seconds, seed)).motion;
}
sim::RokokoPerformer performer_of(const Motion& m) {
    const RigMap rig = map_rig(m.skeleton, m.path);
    return sim::RokokoPerformer(sim::VmcPerformer(m, rig, is_z_up(m, rig, UpAxis::automatic)));
}

TEST(RokokoDecoder, TheSimSendersDatagramsReadBackExactly) {
    const sim::RokokoPerformer perf = performer_of(sim_motion(1, 3));
    Poses poses;
    drivers::RokokoDecoder d(poses, "B");
    const sim::RokokoFramePose& a = perf.frame(3);
    const sim::RokokoFramePose& b = perf.frame(40);
    const Bytes datagram = sim::rokoko_datagram({{"A", &a, 1}, {"B", &b, 1}}, 1.25, perf.fps());
    Fault f;
    ASSERT_FALSE((f = d.feed(datagram)).failed()) << f.field() << " at " << f.offset();
    ASSERT_EQ(poses.got.size(), 1u);
    const drivers::RokokoPose& p = poses.got[0];
    EXPECT_DOUBLE_EQ(p.fps, perf.fps());
    for (int j = 0; j < sim::kRokokoJoints; ++j) {
        const int bi = [&] {
            for (int k = 0; k < kHumanoidBoneCount; ++k)
                if (drivers::kRokokoJointOfBone[k] != nullptr &&
                    std::string(drivers::kRokokoJointOfBone[k]) == sim::rokoko_joint_name(j))
                    return k;
            return -1;
        }();
        ASSERT_GE(bi, 0) << sim::rokoko_joint_name(j);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(p.bones[bi].p[k], b.joints[j].p[k], 1e-6);
        for (int k = 0; k < 4; ++k) EXPECT_NEAR(p.bones[bi].q[k], b.joints[j].q[k], 1e-5);
    }
}

// What the Unity plugin does with a joint (Actor.cs: the bone's world rotation is Studio's
// times the model's offset from Studio's T-pose): Studio's rotation times the inverse of its
// T-pose rotation turns a T-posed bone (Unity's axes: the legs down, the left arm along -X,
// the spine up). The sim sender's rotations turn each bone onto where its joints are sent.
TEST(RokokoPerformer, RotationsTurnStudiosTPoseOntoTheSentJointsAsTheUnityPluginAppliesThem) {
    const sim::RokokoPerformer perf = performer_of(sim_motion(2, 5));
    auto index = [](const char* name) {
        for (int j = 0; j < sim::kRokokoJoints; ++j)
            if (std::string(sim::rokoko_joint_name(j)) == name) return j;
        return -1;
    };
    auto t_pose = [](const char* name) {  // the Blender plugin's table, w, x, y, z
        for (const Joint& j : kTPose)
            if (std::string(j.name) == name) return Eigen::Quaternionf(j.qw, j.qx, j.qy, j.qz);
        return Eigen::Quaternionf::Identity();
    };
    struct Chain {
        const char *joint, *child;
        Eigen::Vector3f t_pose_direction;
    };
    const Chain chains[] = {{"spine", "chest", Eigen::Vector3f::UnitY()},
                            {"leftUpLeg", "leftLeg", -Eigen::Vector3f::UnitY()},
                            {"rightLeg", "rightFoot", -Eigen::Vector3f::UnitY()},
                            {"leftUpperArm", "leftLowerArm", -Eigen::Vector3f::UnitX()},
                            {"rightLowerArm", "rightHand", Eigen::Vector3f::UnitX()},
                            {"leftFoot", "leftToe", Eigen::Vector3f::UnitZ()}};
    double worst = 0;
    for (int f = 0; f < perf.frames(); f += 11)
        for (const Chain& c : chains) {
            const sim::RokokoJointFrame& j = perf.frame(f).joints[index(c.joint)];
            const sim::RokokoJointFrame& k = perf.frame(f).joints[index(c.child)];
            const Eigen::Quaternionf world(j.q[3], j.q[0], j.q[1], j.q[2]);
            const Eigen::Vector3f got = (world * t_pose(c.joint).conjugate()) * c.t_pose_direction;
            const Eigen::Vector3f want =
                Eigen::Vector3f(k.p[0] - j.p[0], k.p[1] - j.p[1], k.p[2] - j.p[2]).normalized();
            worst = std::max(worst, std::acos(std::clamp(static_cast<double>(got.dot(want)), -1.0, 1.0)) * 57.29578);
        }
    EXPECT_LT(worst, 2.0);
}

// ---- the source over loopback ----

drivers::RokokoOptions on_free_port(const std::string& actor = {}) {
    drivers::RokokoOptions o;
    o.port = 0;
    o.wait_s = 5;
    o.actor = actor;
    return o;
}

std::vector<Vec3> joints_of(const stream::StreamSetup& setup, const stream::SkeletonFrame& f) {
    const RotationFkPlan plan(setup.skeleton, setup.rig, false);
    RotationFkPlan::Context context(plan);
    std::vector<Vec3> out(kJointCount);
    plan.run({f.channels.data(), static_cast<std::size_t>(f.channel_count)}, out, context);
    return out;
}

TEST(RokokoSource, StudiosTPoseIsTheRestPoseTheLeftStaysLeftAndRotationsAreWorldOnes) {
    drivers::RokokoSource source(on_free_port());
    sim::UdpSender sender("127.0.0.1", source.port());
    // The left upper arm raised: its world rotation is a turn about Unity's Z (taking -X,
    // the left, to +Y) times its T-pose rotation, as the Unity plugin reads it (Actor.cs:
    // the bone's world rotation is Studio's times the model's offset from Studio's T-pose).
    std::vector<Joint> raised = kTPose;
    const float c = std::cos(-0.25f * 3.14159265f), s = std::sin(-0.25f * 3.14159265f);
    for (int j : {6, 7, 8}) {  // leftUpperArm, leftLowerArm, leftHand
        Joint& k = raised[static_cast<std::size_t>(j)];
        // (c, 0, 0, s) * (w, x, y, z)
        const float w = c * k.qw - s * k.qz, x = c * k.qx - s * k.qy, y = c * k.qy + s * k.qx, z = c * k.qz + s * k.qw;
        k.qw = w, k.qx = x, k.qy = y, k.qz = z;
        k.x = -0.2f;
        k.y = 1.45f + (j == 6 ? 0.0f : j == 7 ? 0.3f : 0.55f);
    }
    std::jthread feeding([&](std::stop_token stop) {
        for (int i = 0; i < 200 && !stop.stop_requested(); ++i) {
            const std::string text = datagram_json({actor_json("Jo", i < 40 ? kTPose : raised)}, i / 60.0, 60);
            sender.send(bytes(text));
            std::this_thread::sleep_for(1ms);
        }
    });
    source.wait_for_sender({});
    EXPECT_EQ(source.actor(), "Jo");
    EXPECT_EQ(source.setup().fps, 60);  // the datagrams' own
    const auto frames = capture(source, 150, 3s);
    feeding.join();
    ASSERT_GE(frames.size(), 150u);
    const stream::StreamSetup setup = source.setup();
    // In Studio's T-pose every local rotation is the identity: the rest pose is the T-pose.
    const float* q = frames[0].channels.data() + kRotationFrameHeader;
    for (std::size_t n = 0; n < setup.skeleton.nodes.size(); ++n)
        EXPECT_NEAR(std::fabs(q[4 * n]), 1.0f, 1e-3f) << setup.skeleton.nodes[n].name;
    const std::vector<Vec3> rest = joints_of(setup, frames[0]);
    // Right-handed Y up, Unity's X mirrored: the left hand (Unity's -X) at +X, up still up.
    EXPECT_NEAR(rest[lwrist].x, 0.75f, 1e-3f);
    EXPECT_NEAR(rest[rwrist].x, -0.75f, 1e-3f);
    EXPECT_NEAR(rest[head].y, 1.6f, 1e-3f);
    EXPECT_NEAR(rest[ltoes].z, 0.15f, 1e-3f);  // forward stays forward
    const std::vector<Vec3> up = joints_of(setup, frames.back());
    EXPECT_NEAR(up[lelbow].x, 0.2f, 1e-3f);
    EXPECT_NEAR(up[lelbow].y, 1.75f, 1e-3f);
    EXPECT_NEAR(up[lwrist].y, 2.0f, 1e-3f);
    EXPECT_NEAR(up[rwrist].x, -0.75f, 1e-3f);  // the other arm where it was
}

struct Sending {
    drivers::RokokoSource source;
    std::jthread sender;
    sim::RokokoSendCounters sent;
    Sending(const sim::RokokoPerformer& perf, const sim::RokokoSendOptions& o, const std::string& actor = {})
        : source(on_free_port(actor)) {
        sender = std::jthread([this, &perf, o](std::stop_token stop) {
            sent = sim::send_rokoko(perf, "127.0.0.1", source.port(), o, stop);
        });
        source.wait_for_sender({});
    }
};

TEST(RokokoSource, EveryPoseSentIsAFrameAtTheDatagramsRate) {
    const sim::RokokoPerformer perf = performer_of(sim_motion(1, 7));
    sim::RokokoSendOptions o;
    o.speed = 4;
    Sending s(perf, o);
    EventLog log;
    log.attach(s.source);
    const auto frames = capture(s.source, static_cast<std::size_t>(perf.frames()), 5s);
    s.sender.join();
    EXPECT_EQ(frames.size(), static_cast<std::size_t>(perf.frames()));
    EXPECT_EQ(s.source.setup().fps, perf.fps());
    EXPECT_EQ(counter(s.source, "lost"), 0);
    for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].index, static_cast<std::int64_t>(i));
    EXPECT_NE(log.detail_of("connected").find("actor 'Performer' (the first heard"), std::string::npos);
    EXPECT_LT(s.sent.largest_datagram, 8000);
}

TEST(RokokoSource, DropsReorderingAndTruncatedJsonAreCountedAndSurvived) {
    const sim::RokokoPerformer perf = performer_of(sim_motion(2, 9));
    sim::RokokoSendOptions o;
    o.speed = 4;
    o.drop = 0.05;
    o.reorder = 0.05;
    o.truncate = 0.05;
    o.seed = 4;
    Sending s(perf, o);
    EventLog log;
    log.attach(s.source);
    const auto frames = capture(s.source, static_cast<std::size_t>(perf.frames()), 2s);
    s.sender.join();
    ASSERT_GT(s.sent.dropped, 0);
    ASSERT_GT(s.sent.reordered, 0);
    ASSERT_GT(s.sent.truncated, 0);
    EXPECT_EQ(counter(s.source, "truncated"), s.sent.truncated);
    EXPECT_GT(counter(s.source, "late"), 0);  // the reordered frames
    EXPECT_GT(counter(s.source, "lost"), 0);
    EXPECT_GT(frames.size(), static_cast<std::size_t>(perf.frames()) * 3 / 4);
    for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].index, frames[i - 1].index);
    // Numbered by the timestamp, every frame sent either a frame or counted lost (a
    // reordered one both lost, when the next came first, and late).
    EXPECT_NEAR(static_cast<double>(frames.size() + counter(s.source, "lost")), perf.frames(), 2);
    EXPECT_NE(log.detail_of("malformed").find("truncated"), std::string::npos);
    // The last fault the decoder returned, where and in what: a datagram cut in half ends early.
    EXPECT_NE(log.detail_of("malformed").find(", the datagram (ends early)): "), std::string::npos)
        << log.detail_of("malformed");
}

TEST(RokokoSource, ActorTakesOneOfTheActorsInEachDatagram) {
    const sim::RokokoPerformer perf = performer_of(sim_motion(1, 11));
    drivers::RokokoSource source(on_free_port("Second"));
    sim::UdpSender sender("127.0.0.1", source.port());
    std::jthread feeding([&](std::stop_token stop) {
        for (int i = 0; i < perf.frames() && !stop.stop_requested(); ++i) {
            // The second actor stands 3 m along Unity's +X (-X right-handed).
            sim::RokokoFramePose moved = perf.frame(i);
            for (auto& j : moved.joints) j.p[0] += 3;
            sender.send(sim::rokoko_datagram({{"First", &perf.frame(i), 1}, {"Second", &moved, 1}}, i / perf.fps(),
                                             perf.fps()));
            std::this_thread::sleep_for(2ms);
        }
    });
    source.wait_for_sender({});
    EXPECT_EQ(source.actor(), "Second");
    const auto frames = capture(source, 40, 3s);
    feeding.request_stop();
    feeding.join();
    ASSERT_GE(frames.size(), 40u);
    EXPECT_LT(frames[5].channels[0], -2.0f);  // the hips' x: the second actor's
    EXPECT_GT(counter(source, "other_actors"), 0);
}

// An actor first heard once the stream runs is taken in (a spare follower made at the
// opening), numbered by a clock of its own as performer 1 and named by Studio's name.
TEST(RokokoSource, AnActorFirstHeardWhileRunningIsTakenIn) {
    const sim::RokokoPerformer perf = performer_of(sim_motion(1, 11));
    ASSERT_GE(perf.frames(), 301);
    drivers::RokokoOptions o = on_free_port();
    o.fps = 120;
    drivers::RokokoSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    std::vector<Bytes> alone, both;
    for (int i = 0; i < 301; ++i) {
        sim::RokokoFramePose moved = perf.frame(i);
        for (auto& j : moved.joints) j.p[0] += 3;
        alone.push_back(sim::rokoko_datagram({{"First", &perf.frame(i), 1}}, 10 + i / 120.0, 120));
        both.push_back(
            sim::rokoko_datagram({{"First", &perf.frame(i), 1}, {"Second", &moved, 1}}, 10 + i / 120.0, 120));
    }
    sender.send(alone[0]);
    source.wait_for_sender({});
    ASSERT_EQ(source.performers(), 1);
    EXPECT_EQ(source.performer_slots(), stream::kMaxPerformers);
    const RunAllocations run = allocations_while_running(
        source, alone.size(), [&](std::size_t i) { sender.send(i >= 20 ? both[i] : alone[i]); });
    // The run ends once 301 frames of either came, however far the decoder is behind the
    // sender on a loaded machine (so over about half the datagrams sent): every datagram
    // decoded gave the first actor its frame (but the one sent late), and each from the
    // 20th on the second actor's.
    const std::int64_t decoded = counter(source, "datagrams");
    EXPECT_GE(decoded, 150);
    EXPECT_GE(run.frames_of[0], decoded - 2);
    EXPECT_GE(run.frames_of[1], decoded - 20 - 2) << "the late actor's frames, from its first pose on";
    EXPECT_EQ(source.performers(), 2);
    EXPECT_EQ(source.performer_name(1), "Second");
    EXPECT_EQ(counter(source, "late_bodies"), 1);
    EXPECT_EQ(counter(source, "other_bodies"), 0);
    // Both actors read from one parse of each datagram, the late one taken in in place.
    EXPECT_EQ(run.allocations, 0u) << "heap allocations while the second actor was taken in";
}

// What `kinedex stream` says of refused datagrams names the reason, the most frequent with
// its count, while the stream runs (the malformed event) and in its summary: not only counts.
TEST(RokokoCli, RefusedDatagramsAreNamedByTheirMostFrequentReasonAsTheyComeAndAtTheEnd) {
    const sim::RokokoPerformer perf = performer_of(sim_motion(2, 27));
    const std::filesystem::path folder = scratch_dir("kinedex_rokoko_faults");
    const std::string patterns = sim_action_patterns(folder);
    const int port = free_local_port(SOCK_DGRAM);
    KinedexProcess receiver("stream --device rokoko:" + std::to_string(port) + " --patterns" + patterns + " --json");
    expect_listening(port, SOCK_DGRAM);
    sim::UdpSender sender("127.0.0.1", port);
    auto datagram = [&](int i) { return sim::rokoko_datagram({{"Jo", &perf.frame(i), 1}}, 10 + i / 60.0, 60); };
    for (int i = 0; i < 60; ++i) {
        sender.send(datagram(i));
        std::this_thread::sleep_for(5ms);
    }
    constexpr int kTruncated = 20, kNotJson = 3;
    for (int i = 0; i < kTruncated + kNotJson; ++i) {
        Bytes d = i < kNotJson ? bytes("not json at all") : datagram(60 + i);
        if (i >= kNotJson) d.resize(d.size() / 2);
        sender.send(d);
        std::this_thread::sleep_for(2ms);
    }
    // The event comes while the stream runs, before it is stopped.
    std::string during;
    for (auto until = std::chrono::steady_clock::now() + 5s;
         during.find("\"malformed\"") == std::string::npos && std::chrono::steady_clock::now() < until;)
        during = receiver.out(), std::this_thread::sleep_for(20ms);
    // Past the report's once a second: the faults after the first event, in the next (the
    // one that counts them all).
    auto last_malformed = [&] {
        std::string detail;
        std::istringstream lines(receiver.out());
        for (std::string line; std::getline(lines, line);) {
            const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
            if (j.is_object() && j.value("event", "") == "malformed") detail = j.value("detail", "");
        }
        return detail;
    };
    const std::string all = " of " + std::to_string(kTruncated + kNotJson);
    for (auto until = std::chrono::steady_clock::now() + 5s;
         last_malformed().find(all) == std::string::npos && std::chrono::steady_clock::now() < until;)
        std::this_thread::sleep_for(20ms);
    EXPECT_EQ(receiver.interrupt(), 0) << receiver.err();
    ASSERT_NE(during.find("\"malformed\""), std::string::npos) << "no malformed event while streaming: " << during;
    const std::string last_detail = last_malformed();
    EXPECT_NE(last_detail.find("most often truncated (the datagram"), std::string::npos) << last_detail;
    EXPECT_NE(last_detail.find(": 20 of 23"), std::string::npos) << last_detail;
    const StreamedLines got = parse_json_lines(receiver.out());
    ASSERT_TRUE(got.summary.contains("source_fault")) << got.summary.dump();
    const auto& fault = got.summary["source_fault"];
    EXPECT_EQ(fault["reason"], "truncated");
    EXPECT_EQ(fault["count"], kTruncated);
    EXPECT_EQ(fault["of"], kTruncated + kNotJson);
    EXPECT_NE(fault["where"].get<std::string>().find("last at byte"), std::string::npos) << fault.dump();
}

TEST(RokokoSource, TheUriNamesItsOptionsAndRefusesOthers) {
    const drivers::RokokoOptions o = drivers::parse_rokoko_uri("0.0.0.0:14100?actor=Jo%20Doe&fps=60");
    EXPECT_EQ(o.host, "0.0.0.0");
    EXPECT_EQ(o.port, 14100);
    EXPECT_EQ(o.fps, 60);
    EXPECT_EQ(o.actor, "Jo Doe");  // %XX is a byte
    EXPECT_EQ(drivers::parse_rokoko_uri("14043?actor=A%26B").actor, "A&B");
    EXPECT_EQ(drivers::parse_rokoko_uri("14043?actor=Jo Doe").actor, "Jo Doe");
    EXPECT_EQ(drivers::parse_rokoko_uri("").port, 14043);
    EXPECT_EQ(drivers::parse_rokoko_uri("").host, "127.0.0.1");
    auto refusal = [](const std::string& uri) {
        try {
            drivers::parse_rokoko_uri(uri);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(refusal("14043?skeleton=x").find("actor, fps, wait, sender"), std::string::npos);
    EXPECT_NE(refusal("14043?actor=" + std::string(64, 'a')).find("1 to 63 bytes"), std::string::npos);
}

TEST(RokokoSource, ReceivingAndDecodingAllocatesNothing) {
    const sim::RokokoPerformer perf = performer_of(sim_motion(3, 15));
    ASSERT_GE(perf.frames(), 301);
    drivers::RokokoOptions o = on_free_port();
    o.fps = 120;
    drivers::RokokoSource source(o);
    sim::UdpSender sender("127.0.0.1", source.port());
    std::vector<Bytes> datagrams;
    for (int i = 0; i < 301; ++i)
        datagrams.push_back(sim::rokoko_datagram({{"Performer", &perf.frame(i), 1}}, 10 + i / 120.0, 120));
    sender.send(datagrams[0]);
    source.wait_for_sender({});
    const RunAllocations run =
        allocations_while_running(source, datagrams.size(), [&](std::size_t i) { sender.send(datagrams[i]); });
    EXPECT_EQ(run.frames, 301);
    // simdjson's parser and the datagram's padded copy are the decoder's, allocated when it
    // was made (docs/design.md, "Rokoko decoded with simdjson"); nlohmann-json's SAX parser
    // before it allocated a few times a datagram.
    EXPECT_EQ(run.allocations, 0u) << "heap allocations while 300 datagrams were received and decoded";
}

}  // namespace
}  // namespace kinedex::test
