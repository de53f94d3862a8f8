// Readers and forward kinematics against chains computed by hand.
#include <filesystem>
#include <fstream>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/kinematics.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

const char* kTwoJointBvh =
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
    "Yrotation\n"
    "  JOINT A\n  {\n\tOFFSET 0 2 0\n\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\tEnd Site\n\t{\n\t\tOFFSET 1 0 0\n\t}\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n"
    "1 2 3 0 0 0 0 0 0\n1 2 3 90 0 0 0 0 90\n";

void expect_near(const Eigen::Vector3d& a, Eigen::Vector3d b, double tol = 1e-5) {
    EXPECT_NEAR((a - b).norm(), 0.0, tol) << "got " << a.transpose() << " expected " << b.transpose();
}

TEST(Bvh, ForwardKinematicsMatchesHandComputedChain) {
    Motion m = parse_bvh("two.bvh", kTwoJointBvh);
    ASSERT_EQ(m.frames, 2);
    EXPECT_DOUBLE_EQ(m.fps, 2.0);
    ASSERT_EQ(m.skeleton.nodes.size(), 3u);
    std::vector<Eigen::Vector3d> p;
    node_positions(m.skeleton, m.frame(0), p);
    expect_near(p[1], {1, 4, 3});
    expect_near(p[2], {2, 4, 3});
    // Root Rz(90) carries A to (1,2,3) + (-2,0,0); A's own Ry(90) then Rz(90) turn (1,0,0) into (0,0,-1).
    node_positions(m.skeleton, m.frame(1), p);
    expect_near(p[1], {-1, 2, 3});
    expect_near(p[2], {-1, 2, 2});
}

TEST(Bvh, LineEndingsDoNotMatter) {
    std::string crlf, cr;
    for (char c : std::string(kTwoJointBvh)) {
        crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
        cr += c == '\n' ? '\r' : c;
    }
    Motion a = parse_bvh("lf.bvh", kTwoJointBvh), b = parse_bvh("crlf.bvh", crlf), c = parse_bvh("cr.bvh", cr);
    EXPECT_EQ(a.channels, b.channels);
    EXPECT_EQ(a.channels, c.channels);
}

TEST(Bvh, MixedChannelOrdersAndTranslationOnEveryJoint) {
    const char* text =
        "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
        "JOINT C\n{\nOFFSET 5 5 5\nCHANNELS 6 Xposition Yposition Zposition Yrotation Zrotation Xrotation\n"
        "End Site\n{\nOFFSET 0 1 0\n}\n}\n}\nMOTION\nFrames:\t1\nFrame Time: 1\n0 0 0 0 3 0 0 0 -90\n";
    Motion m = parse_bvh("m.bvh", text);
    std::vector<Eigen::Vector3d> p;
    node_positions(m.skeleton, m.frame(0), p);
    // The translation channels replace C's offset; Rx(-90) turns (0,1,0) into (0,0,-1).
    expect_near(p[1], {0, 3, 0});
    expect_near(p[2], {0, 3, -1});
}

const char* kAsf =
    "# comment with a Latin-1 byte: \xfc\n:version 1.10\n:units\n  mass 1.0\n  length 1.0\n  angle deg\n"
    ":documentation\n  free text\n:root\n   order TX TY TZ RX RY RZ\n   axis XYZ\n   position 0 0 0\n"
    "   orientation 0 0 0\n:bonedata\n  begin\n     id 1\n     name b1\n     direction 1 0 0\n     length 10\n"
    "     axis 0 0 90  XYZ\n    dof rx\n    limits (-180.0 180.0)\n  end\n:hierarchy\n  begin\n    root b1\n"
    "  end\n";

TEST(AsfAmc, ForwardKinematicsMatchesHandComputedChain) {
    Skeleton sk = parse_asf("t.asf", kAsf);
    ASSERT_EQ(sk.nodes.size(), 2u);
    EXPECT_EQ(sk.channel_count, 7);
    Motion m = parse_amc(
        "t.amc", ":FULLY-SPECIFIED\r\n:DEGREES\r\n1\nroot 0 0 0 0 0 0\r\nb1 0\n2\nroot 10 0 0 0 0 90\nb1 90\n", sk);
    ASSERT_EQ(m.frames, 2);
    const double k = 0.0254;  // inches to metres at `length 1.0`
    std::vector<Eigen::Vector3d> p;
    node_positions(m.skeleton, m.frame(0), p);
    expect_near(p[1], Eigen::Vector3d(10, 0, 0) * k);
    // b1 rotates 90 degrees about its local x axis, which the bone axis (Rz 90) puts on world Y:
    // (10,0,0) -> (0,0,-10); the root's Rz(90) leaves that, and the root moved to (10,0,0).
    node_positions(m.skeleton, m.frame(1), p);
    expect_near(p[0], Eigen::Vector3d(10, 0, 0) * k);
    expect_near(p[1], Eigen::Vector3d(10, 0, -10) * k);
}

TEST(AsfAmc, LengthUnitScales) {
    std::string text = kAsf;
    text.replace(text.find("length 1.0"), 10, "length 0.5");
    Skeleton sk = parse_asf("t.asf", text);
    EXPECT_NEAR(sk.nodes[1].offset.norm(), 10 * 0.0254 / 0.5, 1e-9);
}

TEST(AsfAmc, FindsTheSkeletonByLongestPrefix) {
    namespace fs = std::filesystem;
    fs::path dir = fs::temp_directory_path() / "kinedex_asf_rule";
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const char* f : {"HDM_b.asf", "HDM_bd.asf", "HDM_bd_squat1Reps_001_120.AMC", "other.amc"})
        std::ofstream(dir / f) << "";
    EXPECT_EQ(fs::path(find_asf_for((dir / "HDM_bd_squat1Reps_001_120.AMC").string())).filename(), "HDM_bd.asf");
    EXPECT_THROW(find_asf_for((dir / "other.amc").string()), InputError) << "two candidates, neither a prefix";
    fs::remove(dir / "HDM_b.asf");
    EXPECT_EQ(fs::path(find_asf_for((dir / "other.amc").string())).filename(), "HDM_bd.asf") << "the only one";
    fs::remove_all(dir);
}

TEST(Clip, Syntax) {
    Clip c = parse_clip("a/b@c.amc@10:20");
    EXPECT_EQ(c.file, "a/b@c.amc");
    EXPECT_EQ(c.start, 10);
    EXPECT_EQ(*c.end, 20);
    EXPECT_FALSE(parse_clip("x.bvh").end.has_value());
    EXPECT_THROW(parse_clip("x.bvh@20:10"), InputError);
}

TEST(RigNames, SidesAndBases) {
    EXPECT_EQ(split_joint_name("mixamorig:LeftUpLeg").side, 'L');
    EXPECT_EQ(split_joint_name("mixamorig:LeftUpLeg").base, "upleg");
    EXPECT_EQ(split_joint_name("rShldr").side, 'R');
    EXPECT_EQ(split_joint_name("lowerback").side, 0);
    EXPECT_EQ(split_joint_name("lfemur").side, 'L');
    EXPECT_EQ(split_joint_name("upperleg01.L").side, 'L');
    EXPECT_EQ(split_joint_name("right_knee").base, "knee");
    EXPECT_EQ(split_joint_name("LHipJoint").side, 'L');
    EXPECT_EQ(split_joint_name("root").side, 0);
}

}  // namespace
}  // namespace kinedex::test
