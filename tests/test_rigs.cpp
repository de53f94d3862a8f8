// The rigs people have: a root on the floor, limbs in numbered parts, no neck, a rest pose
// that folds the clavicles; each a constructed rig whose features a person would name
// looking at its pose. And a user's joint map, and what the readers found in such files.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/joint_map.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

// A BVH rig written joint by joint: every joint has Z, X, Y rotation channels (the root
// its position too); a frame gives some joints' rotations in degrees, the rest zero.
struct RigJoint {
    std::string name;
    std::string parent;  // "" for the root
    Vec3 offset;
    Vec3 end_site{};  // an end site below it, when not zero
};
using FramePose = std::map<std::string, Vec3>;  // joint -> (z, x, y) degrees; "@" -> root position

std::string bvh_text(const std::vector<RigJoint>& joints, const std::vector<FramePose>& frames) {
    std::string out = "HIERARCHY\n";
    std::vector<std::string> order;  // channels in file order
    std::function<void(const RigJoint&, int)> write = [&](const RigJoint& j, int depth) {
        const std::string pad(static_cast<std::size_t>(depth), ' ');
        out += pad + (j.parent.empty() ? "ROOT " : "JOINT ") + j.name + "\n" + pad + "{\n";
        out += pad + " OFFSET " + std::to_string(j.offset.x) + " " + std::to_string(j.offset.y) + " " +
               std::to_string(j.offset.z) + "\n";
        out += pad + (j.parent.empty() ? " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                                       : " CHANNELS 3 Zrotation Xrotation Yrotation\n");
        order.push_back(j.name);
        for (const RigJoint& c : joints)
            if (c.parent == j.name) write(c, depth + 1);
        if (norm(j.end_site) > 0)
            out += pad + " End Site\n" + pad + " {\n" + pad + "  OFFSET " + std::to_string(j.end_site.x) + " " +
                   std::to_string(j.end_site.y) + " " + std::to_string(j.end_site.z) + "\n" + pad + " }\n";
        out += pad + "}\n";
    };
    write(joints.front(), 0);
    out += "MOTION\nFrames: " + std::to_string(frames.size()) + "\nFrame Time: 0.0083333\n";
    for (const FramePose& f : frames) {
        std::string line;
        for (const std::string& name : order) {
            if (name == joints.front().name) {
                const Vec3 p = f.count("@") ? f.at("@") : joints.front().offset;
                line += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + " ";
            }
            const Vec3 r = f.count(name) ? f.at(name) : Vec3{};
            line += std::to_string(r.x) + " " + std::to_string(r.y) + " " + std::to_string(r.z) + " ";
        }
        out += line + "\n";
    }
    return out;
}

struct Read {
    Motion motion;
    RigMap rig;
    RigReport why;
    BodyUnits units;
    std::vector<FrameCodes> codes;
    std::string node(Joint j) const { return motion.skeleton.nodes[static_cast<std::size_t>(rig.node[j])].name; }
};

Read read_rig(const std::vector<RigJoint>& joints, const std::vector<FramePose>& frames) {
    Read r;
    r.motion = parse_bvh("rig.bvh", bvh_text(joints, frames));
    r.rig = map_rig(r.motion.skeleton, r.motion.path, &r.why);
    r.units = rest_body_units(r.motion.skeleton, r.rig);
    r.codes = compute_features(compute_poses(r.motion, r.rig, UpAxis::y), r.units);
    return r;
}

bool on(const Read& r, std::size_t frame, const char* feature) {
    return bit(r.codes.at(frame), feature);
}

// Arms, spine and head shared by the constructed rigs (centimetres, Y up, facing +Z, the
// left at +X): clavicles from `chest`, straight sideways arms.
std::vector<RigJoint> upper_body(const std::string& chest, const std::string& suffix_l, const std::string& suffix_r) {
    std::vector<RigJoint> j;
    for (int side : {1, -1}) {
        const std::string s = side > 0 ? suffix_l : suffix_r;
        const float x = static_cast<float>(side);
        j.push_back({"clavicle" + s, chest, {4 * x, 10, 0}});
        j.push_back({"upperarm" + s, "clavicle" + s, {12 * x, 0, 0}});
        j.push_back({"lowerarm" + s, "upperarm" + s, {28 * x, 0, 0}});
        j.push_back({"hand" + s, "lowerarm" + s, {25 * x, 0, 0}, {9 * x, 0, 0}});
    }
    return j;
}

// Unreal's mannequin: a root on the floor, the pelvis above it.
std::vector<RigJoint> floor_root_rig() {
    std::vector<RigJoint> j = {{"root", "", {0, 0, 0}}, {"pelvis", "root", {0, 95, 0}}};
    for (int side : {1, -1}) {
        const std::string s = side > 0 ? "_l" : "_r";
        const float x = static_cast<float>(side);
        j.push_back({"thigh" + s, "pelvis", {10 * x, -5, 0}});
        j.push_back({"calf" + s, "thigh" + s, {0, -42, 0}});
        j.push_back({"foot" + s, "calf" + s, {0, -42, 0}});
        j.push_back({"ball" + s, "foot" + s, {0, -6, 12}, {0, 0, 5}});
    }
    j.push_back({"spine_01", "pelvis", {0, 10, 0}});
    j.push_back({"spine_02", "spine_01", {0, 15, 0}});
    j.push_back({"spine_03", "spine_02", {0, 15, 0}});
    j.push_back({"neck_01", "spine_03", {0, 15, 0}});
    j.push_back({"head", "neck_01", {0, 10, 0}, {0, 20, 0}});
    for (const RigJoint& a : upper_body("spine_03", "_l", "_r")) j.push_back(a);
    return j;
}

TEST(Rigs, ARootOnTheFloorIsNotTheBodysRoot) {
    const Read r = read_rig(floor_root_rig(), std::vector<FramePose>(12));
    EXPECT_EQ(r.node(root), "pelvis") << r.why.why[root];
    for (std::size_t f = 0; f < r.codes.size(); ++f) {
        EXPECT_FALSE(on(r, f, "lfoot_raised")) << "standing still, frame " << f;
        EXPECT_FALSE(on(r, f, "rfoot_raised")) << "standing still, frame " << f;
    }
    // The file's root still carries the body: moved, the whole body moves.
    std::vector<FramePose> walk(12);
    for (std::size_t f = 0; f < walk.size(); ++f) walk[f]["@"] = {0, 0, 2.0f * static_cast<float>(f)};
    EXPECT_TRUE(on(read_rig(floor_root_rig(), walk), 11, "root_fast")) << "2 cm a frame at 120 fps";
}

// MakeHuman's default rig: thighs, shins, upper arms and forearms in two numbered parts.
std::vector<RigJoint> split_limb_rig() {
    std::vector<RigJoint> j = {{"root", "", {0, 95, 0}}};
    for (int side : {1, -1}) {
        const std::string s = side > 0 ? ".L" : ".R";
        const float x = static_cast<float>(side);
        j.push_back({"pelvis" + s, "root", {9 * x, -3, 0}});
        j.push_back({"upperleg01" + s, "pelvis" + s, {0, -2, 0}});
        j.push_back({"upperleg02" + s, "upperleg01" + s, {0, -21, 0}});
        j.push_back({"lowerleg01" + s, "upperleg02" + s, {0, -21, 0}});
        j.push_back({"lowerleg02" + s, "lowerleg01" + s, {0, -21, 0}});
        j.push_back({"foot" + s, "lowerleg02" + s, {0, -21, 0}});
        j.push_back({"toe1-1" + s, "foot" + s, {0, -6, 12}, {0, 0, 4}});
        j.push_back({"clavicle" + s, "spine01", {4 * x, 10, 0}});
        j.push_back({"shoulder01" + s, "clavicle" + s, {6 * x, 0, 0}});
        j.push_back({"upperarm01" + s, "shoulder01" + s, {6 * x, 0, 0}});
        j.push_back({"upperarm02" + s, "upperarm01" + s, {14 * x, 0, 0}});
        j.push_back({"lowerarm01" + s, "upperarm02" + s, {14 * x, 0, 0}});
        j.push_back({"lowerarm02" + s, "lowerarm01" + s, {12 * x, 0, 0}});
        j.push_back({"wrist" + s, "lowerarm02" + s, {13 * x, 0, 0}, {9 * x, 0, 0}});
    }
    j.push_back({"spine03", "root", {0, 10, 0}});
    j.push_back({"spine02", "spine03", {0, 15, 0}});
    j.push_back({"spine01", "spine02", {0, 15, 0}});
    j.push_back({"neck01", "spine01", {0, 15, 0}});
    j.push_back({"head", "neck01", {0, 10, 0}, {0, 20, 0}});
    return j;
}

TEST(Rigs, ALimbInNumberedPartsBendsAtTheJointBetweenThighAndShin) {
    const std::vector<RigJoint> rig = split_limb_rig();
    // Frame 0 standing; 1: the left knee bent 90 degrees (the upper shin part turns);
    // 2: only the lower shin part turned (a kink below the knee, the knee itself straight).
    const Read r = read_rig(rig, {{}, {{"lowerleg01.L", {0, 90, 0}}}, {{"lowerleg02.L", {0, 90, 0}}}});
    EXPECT_EQ(r.node(lknee), "lowerleg01.L") << r.why.why[lknee];
    EXPECT_EQ(r.node(lhip), "upperleg01.L") << r.why.why[lhip];
    EXPECT_EQ(r.node(lelbow), "lowerarm01.L") << r.why.why[lelbow];
    EXPECT_EQ(r.node(lshoulder), "upperarm01.L") << r.why.why[lshoulder];
    EXPECT_FALSE(on(r, 0, "lknee_bent"));
    EXPECT_TRUE(on(r, 1, "lknee_bent")) << "a knee bent 90 degrees";
    EXPECT_FALSE(on(r, 1, "rknee_bent"));
    EXPECT_FALSE(on(r, 2, "lknee_bent")) << "the angle at the true knee is 180 degrees";
}

TEST(Rigs, WithoutANeckTheNeckIsTheHeadsBaseAndTheChestWhereTheArmsHang) {
    std::vector<RigJoint> rig = {{"Hips", "", {0, 95, 0}}};
    for (int side : {1, -1}) {
        const std::string s = side > 0 ? "Left" : "Right";
        const float x = static_cast<float>(side);
        rig.push_back({s + "UpLeg", "Hips", {10 * x, -5, 0}});
        rig.push_back({s + "Leg", s + "UpLeg", {0, -42, 0}});
        rig.push_back({s + "Foot", s + "Leg", {0, -42, 0}, {0, -6, 14}});
        rig.push_back({s + "Shoulder", "Spine2", {4 * x, 10, 0}});
        rig.push_back({s + "Arm", s + "Shoulder", {12 * x, 0, 0}});
        rig.push_back({s + "ForeArm", s + "Arm", {28 * x, 0, 0}});
        rig.push_back({s + "Hand", s + "ForeArm", {25 * x, 0, 0}, {9 * x, 0, 0}});
    }
    rig.push_back({"Spine", "Hips", {0, 10, 0}});
    rig.push_back({"Spine1", "Spine", {0, 15, 0}});
    rig.push_back({"Spine2", "Spine1", {0, 15, 0}});
    rig.push_back({"Head", "Spine2", {0, 25, 0}, {0, 20, 0}});
    // The arms straight out sideways (the rest), then hanging down at the sides.
    const Read r = read_rig(rig, {{}, {{"LeftArm", {-80, 0, 0}}, {"RightArm", {80, 0, 0}}}});
    EXPECT_EQ(r.node(neck), "Head") << r.why.why[neck];
    EXPECT_EQ(r.node(chest), "Spine2") << r.why.why[chest];
    for (std::size_t f : {0u, 1u}) {
        EXPECT_FALSE(on(r, f, "lhand_raised")) << "hands at shoulder height or below, frame " << f;
        EXPECT_FALSE(on(r, f, "rhand_raised")) << "frame " << f;
    }
}

// The same arm motion on two rigs with the same bones: a T-pose rest, and a rest that
// folds the clavicles (the shoulders turned in by 120 degrees, LAFAN1-style), its frames
// turning them back out. The features must not tell them apart.
TEST(Rigs, AFoldedRestPoseGivesTheFeaturesOfATPoseRest) {
    const float fold = 120;
    auto rig = [&](bool folded) {
        std::vector<RigJoint> j = floor_root_rig();
        for (RigJoint& a : j) {
            if (!folded) continue;
            const float side = a.name.ends_with("_l") ? 1.0f : -1.0f;
            if (a.name.starts_with("upperarm")) {
                // The offset below the clavicle, turned in about Z.
                const float c = std::cos(fold * 3.14159265f / 180), s = std::sin(fold * 3.14159265f / 180) * side;
                a.offset = {a.offset.x * c - a.offset.y * s, a.offset.x * s + a.offset.y * c, a.offset.z};
            }
        }
        return j;
    };
    std::vector<FramePose> t_pose_frames, folded_frames;
    for (int f = 0; f < 240; ++f) {
        const float swing = -70 + 60 * std::sin(static_cast<float>(f) * 0.05f);  // arms up and down
        FramePose t, k;
        t["upperarm_l"] = {swing, 0, 0};
        t["upperarm_r"] = {-swing, 0, 0};
        // Folded: the clavicle turns the shoulder back out, the upper arm takes it back.
        k["clavicle_l"] = {-fold, 0, 0};
        k["clavicle_r"] = {fold, 0, 0};
        k["upperarm_l"] = {swing + fold, 0, 0};
        k["upperarm_r"] = {-swing - fold, 0, 0};
        t_pose_frames.push_back(t);
        folded_frames.push_back(k);
    }
    const Read t = read_rig(rig(false), t_pose_frames), k = read_rig(rig(true), folded_frames);
    EXPECT_NEAR(k.units.shoulder_width, t.units.shoulder_width, 1e-3f) << "from the bones, not the folded rest";
    ASSERT_EQ(t.codes.size(), k.codes.size());
    for (std::size_t f = 0; f < t.codes.size(); ++f) ASSERT_EQ(t.codes[f], k.codes[f]) << "frame " << f;
    int sideways = 0;
    for (std::size_t f = 0; f < t.codes.size(); ++f) sideways += on(t, f, "larm_sideways");
    EXPECT_GT(sideways, 0);
    EXPECT_LT(sideways, static_cast<int>(t.codes.size()));
}

TEST(Rigs, AJointMapIsTakenAsGivenAndChecked) {
    std::vector<RigJoint> rig = floor_root_rig();
    for (RigJoint& j : rig) {
        // Names no rule knows: the knees.
        if (j.name.starts_with("calf")) j.name = "segB" + j.name.substr(4);
        if (j.parent.starts_with("calf")) j.parent = "segB" + j.parent.substr(4);
    }
    Motion m = parse_bvh("rig.bvh", bvh_text(rig, std::vector<FramePose>(2)));
    auto name_of = [&m](const RigMap& map, Joint j) {
        return m.skeleton.nodes[static_cast<std::size_t>(map.node[j])].name;
    };
    EXPECT_EQ(name_of(map_rig(m.skeleton, m.path), root), "pelvis") << "the rules' choice";
    // The map overrides the rules: the root where they would not put it.
    assign_joints(m.skeleton, parse_joint_map("map.json", R"({"lknee": "segB_l", "root": "root"})"), m.path);
    RigReport why;
    const RigMap map = map_rig(m.skeleton, m.path, &why);
    EXPECT_EQ(name_of(map, root), "root");
    EXPECT_EQ(name_of(map, lknee), "segB_l");
    EXPECT_EQ(why.why[root], "your joint map");
    EXPECT_EQ(why.why[lknee], "your joint map");
    EXPECT_EQ(
        error_of([&] { assign_joints(m.skeleton, parse_joint_map("map.json", R"({"lknee": "calf_l"})"), m.path); }),
        "map.json: 'lknee': rig.bvh has no joint 'calf_l'");
    EXPECT_EQ(error_of([&] { parse_joint_map("map.json", R"({"knee": "calf_l"})"); }).substr(0, 40),
              "map.json: 'knee' is not a standard joint");
}

TEST(Rigs, HumanIkAndCmuRigsMapAsBefore) {
    // A rig of the common families keeps its mapping: what the zoo and the real data need
    // (tests/test_real_data.cpp checks the HDM05 and CMU features bit for bit).
    std::vector<RigJoint> rig = floor_root_rig();
    rig.erase(rig.begin());  // the pelvis is the file's root
    rig.front().parent = "";
    const Read r = read_rig(rig, std::vector<FramePose>(2));
    EXPECT_EQ(r.node(root), "pelvis");
    EXPECT_EQ(r.node(neck), "neck_01");
    EXPECT_EQ(r.node(chest), "spine_03");
    EXPECT_EQ(r.node(lknee), "calf_l");
}

// ---- what the readers found in such files ----

TEST(RigFiles, AnAmcFrameMayListItsBonesInAnotherOrder) {
    sim::Session s = sim::make_session(sim::spec_for_duration({sim::Action::wave}, 1, 3));
    const auto names = sim::asf_bone_names(s.motion.skeleton);
    const std::string asf = format_asf(s.motion, names);
    std::string amc = format_amc(s.motion, names);
    const Skeleton sk = parse_asf("s.asf", asf);
    const Motion want = parse_amc("s.amc", amc, sk, s.motion.fps);
    // Frame 5's bone lines reversed.
    const auto at = amc.find("\n5\n") + 3, end = amc.find("\n6\n") + 1;
    std::vector<std::string> lines;
    for (std::size_t p = at; p < end;) {
        const auto e = amc.find('\n', p);
        lines.push_back(amc.substr(p, e + 1 - p));
        p = e + 1;
    }
    std::string reversed;
    for (auto it = lines.rbegin(); it != lines.rend(); ++it) reversed += *it;
    amc.replace(at, end - at, reversed);
    const Motion got = parse_amc("s.amc", amc, sk, s.motion.fps);
    ASSERT_EQ(got.frames, want.frames);
    for (std::size_t i = 0; i < want.channels.size(); ++i) ASSERT_EQ(got.channels[i], want.channels[i]) << i;
    // Cut in the middle of the last frame: said as it is.
    const std::string cut = amc.substr(0, amc.rfind('\n', amc.size() - 2 - 80) + 1);
    const std::string e = error_of([&] { parse_amc("s.amc", cut, sk, s.motion.fps); });
    EXPECT_NE(e.find("has only"), std::string::npos) << e;
}

std::string one_joint_bvh(const std::string& frame_time, const std::string& values) {
    return "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: "
           "1\nFrame Time: " +
           frame_time + "\n" + values + "\n";
}

TEST(RigFiles, ByteOrderMarkFrameTimeHugeValuesAndRawBytes) {
    // A UTF-8 byte-order mark before HIERARCHY is read.
    EXPECT_EQ(parse_bvh("bom.bvh", "\xEF\xBB\xBF" + one_joint_bvh("0.1", "0 0 0")).frames, 1);
    EXPECT_EQ(error_of([&] { parse_bvh("t.bvh", one_joint_bvh("1e300", "0 0 0")); }).substr(0, 32),
              "t.bvh:9: frame time out of range");
    // A value far out of range names its frame's line.
    std::string rig = bvh_text(floor_root_rig(), std::vector<FramePose>(3));
    const auto line3 = rig.rfind('\n', rig.size() - 2) + 1;    // the last frame's line
    rig.replace(line3, rig.find(' ', line3) - line3, "1e30");  // the root's x
    const std::size_t lines_before = static_cast<std::size_t>(std::count(rig.begin(), rig.begin() + line3, '\n'));
    const std::string e = error_of([&] {
        const std::string path = std::filesystem::temp_directory_path() / "kinedex_huge.bvh";
        std::ofstream(path) << rig;
        load_motion(path);
    });
    EXPECT_NE(e.find(".bvh:" + std::to_string(lines_before + 1) + ": frame 2: joint"), std::string::npos) << e;
    // Bytes that are not UTF-8 are escaped in a message, never echoed.
    const std::string raw = error_of([&] { parse_bvh("r.bvh", one_joint_bvh("0.1", "0 \xFF\xFE 0")); });
    EXPECT_EQ(raw, "r.bvh:10: bad number '\\xFF\\xFE'");
    EXPECT_EQ(printable("caf\xC3\xA9\t\x01"), "caf\xC3\xA9\t\\x01") << "whole UTF-8 passes, control bytes do not";
}

}  // namespace
}  // namespace kinedex::test

namespace kinedex::test {
namespace {

std::uint64_t fnv1a(std::string_view s) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    return h;
}

// Every HDM05 and CMU file reads as it did before the rig rules of issue 16: the features
// and segments the command prints, digested, against tests/golden/real_data_features.tsv.
TEST(RigFiles, RealDataRigsReadBitForBitAsBefore) {
    KINEDEX_REQUIRE_DATA();
    std::ifstream golden(std::string(KINEDEX_SOURCE_DIR) + "/tests/golden/real_data_features.tsv");
    std::string line;
    int checked = 0;
    while (std::getline(golden, line)) {
        if (line.empty() || line[0] == '#' || line.starts_with("file\t")) continue;
        const auto tab = line.find('\t');
        const std::string file = data_dir() + "/" + line.substr(0, tab), want = line.substr(tab + 1);
        CliRun r = run_kinedex("features " + file + " --json");
        ASSERT_EQ(r.status, 0) << r.err;
        for (std::size_t at; (at = r.out.find(file)) != std::string::npos;) r.out.replace(at, file.size(), "FILE");
        char got[17];
        std::snprintf(got, sizeof got, "%016llx", static_cast<unsigned long long>(fnv1a(r.out)));
        EXPECT_EQ(got, want) << file;
        ++checked;
    }
    EXPECT_EQ(checked, 192);
}

// `kinedex rig` on the zoo: every file INDEX.tsv says maps is explained joint by joint;
// every file it says is refused is refused, by name.
TEST(RigFiles, RigExplainsEveryMappingOfTheZoo) {
    KINEDEX_REQUIRE_DATA();
    std::ifstream index(data_dir() + "/bvh-zoo/INDEX.tsv");
    std::string line;
    std::getline(index, line);
    int mapped = 0;
    while (std::getline(index, line)) {
        std::stringstream f(line);
        std::string file, rig, expect;
        std::getline(f, file, '\t');
        std::getline(f, rig, '\t');
        std::getline(f, expect, '\t');
        const CliRun r = run_kinedex("rig " + data_dir() + "/bvh-zoo/" + file + " --json");
        if (expect == "map") {
            ASSERT_EQ(r.status, 0) << file << ": " << r.err;
            const auto j = nlohmann::json::parse(r.out);
            ASSERT_EQ(j["joints"].size(), kJointCount);
            for (const auto& joint : j["joints"]) EXPECT_FALSE(joint["why"].get<std::string>().empty()) << file;
            ++mapped;
        } else if (expect == "refuse") {
            EXPECT_EQ(r.status, 1) << file;
            EXPECT_NE(r.err.find("cannot map the rig"), std::string::npos) << file << ": " << r.err;
        }
    }
    EXPECT_GE(mapped, 10);
}

TEST(RigFiles, MapOnTheCommandLine) {
    const std::string dir = std::filesystem::temp_directory_path() / ("kinedex_map_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/rig.bvh") << bvh_text(floor_root_rig(), std::vector<FramePose>(3));
    std::ofstream(dir + "/good.json") << R"({"lknee": "calf_l"})";
    std::ofstream(dir + "/bad.json") << R"({"lknee": "knee_l"})";
    const CliRun good = run_kinedex("rig " + dir + "/rig.bvh --map " + dir + "/good.json --json");
    ASSERT_EQ(good.status, 0) << good.err;
    EXPECT_NE(good.out.find(R"({"joint":"lknee","rig_joint":"calf_l","why":"your joint map"})"), std::string::npos);
    const CliRun bad = run_kinedex("features " + dir + "/rig.bvh --map " + dir + "/bad.json");
    EXPECT_EQ(bad.status, 1);
    EXPECT_EQ(bad.err, "kinedex: " + dir + "/bad.json: 'lknee': " + dir + "/rig.bvh has no joint 'knee_l'\n");
    EXPECT_EQ(bad.out, "");
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinedex::test
