// Bad input: one clear error naming the file and the line, never a crash.
#include <filesystem>
#include <fstream>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

const std::string kHeader =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    " JOINT A\n {\n  OFFSET 0 2 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 1 0 0\n  }\n"
    " }\n}\nMOTION\n";

void expect_error(const std::string& text, const std::string& place, const std::string& words) {
    std::string msg = error_of([&] { parse_bvh("bad.bvh", text); });
    EXPECT_NE(msg.find("bad.bvh:" + place), std::string::npos) << "message: " << msg;
    EXPECT_NE(msg.find(words), std::string::npos) << "message: " << msg;
}

TEST(BadBvh, FramesCountDisagreesWithData) {
    expect_error(kHeader + "Frames: 3\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n", "20",
                 "'Frames: 3' but 2 frame lines");
    expect_error(kHeader + "Frames: 1\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n", "20",
                 "more frame lines");
}

TEST(BadBvh, TruncatedFrameLine) {
    expect_error(kHeader + "Frames: 2\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n0 0 0 0\n", "20", "4 values, expected 9");
}

TEST(BadBvh, GarbledAndNonFiniteNumbers) {
    expect_error(kHeader + "Frames: 1\nFrame Time: 0.1\n0 0 0 0 x7 0 0 0 0\n", "19", "bad number 'x7'");
    expect_error(kHeader + "Frames: 1\nFrame Time: 0.1\n0 0 nan 0 0 0 0 0 0\n", "19", "bad number 'nan'");
    expect_error(kHeader + "Frames: 1\nFrame Time: 0.1\n0 0 inf 0 0 0 0 0 0\n", "19", "bad number");
    expect_error(kHeader + "Frames: 1\nFrame Time: 0.1\n0 0 1e999 0 0 0 0 0 0\n", "19", "bad number");
}

TEST(BadBvh, ZeroFramesAndTruncatedHierarchy) {
    std::string msg = error_of([&] { parse_bvh("bad.bvh", kHeader + "Frames: 0\nFrame Time: 0.1\n"); });
    EXPECT_NE(msg.find("no frames"), std::string::npos) << msg;
    expect_error(kHeader.substr(0, 120), "", "file ends");
    expect_error("garbage\n", "1", "not a BVH file");
}

TEST(BadAsfAmc, UnknownBoneAndWrongValueCount) {
    const std::string asf =
        ":units\n length 1\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n position 0 0 0\n orientation 0 0 "
        "0\n"
        ":bonedata\n begin\n name b1\n direction 0 1 0\n length 1\n axis 0 0 0 XYZ\n dof rx ry\n end\n"
        ":hierarchy\n begin\n root b1\n end\n";
    Skeleton sk = parse_asf("s.asf", asf);
    std::string msg = error_of([&] { parse_amc("m.amc", "1\nroot 0 0 0 0 0 0\nb2 1 2\n", sk); });
    EXPECT_NE(msg.find("m.amc:3: unknown bone 'b2'"), std::string::npos) << msg;
    msg = error_of([&] { parse_amc("m.amc", "1\nroot 0 0 0 0 0 0\nb1 1\n", sk); });
    EXPECT_NE(msg.find("m.amc:3: bone 'b1' needs 2 values, found 1"), std::string::npos) << msg;
    msg = error_of([&] { parse_amc("m.amc", "1\nroot 0 0 0 0 0 0\nb1 1 2\n3\n", sk); });
    EXPECT_NE(msg.find("m.amc:4: frame number 3, expected 2"), std::string::npos) << msg;
    msg = error_of([&] { parse_amc("m.amc", ":FULLY-SPECIFIED\n", sk); });
    EXPECT_NE(msg.find("m.amc: no frames"), std::string::npos) << msg;
    msg = error_of([&] { parse_amc("m.amc", "1\nroot 0 0 0 0 0 0\nb1 1 2\n2\nroot 0 0 0 0 0 0\n", sk); });
    EXPECT_NE(msg.find("frame 2 has only 1 of the first frame's 2 bones"), std::string::npos) << msg;
    msg = error_of([&] { parse_asf("s.asf", asf.substr(0, asf.size() - 20)); });
    EXPECT_NE(msg.find("s.asf:"), std::string::npos) << msg;
}

TEST(BadInput, MissingAsfAndMissingFile) {
    namespace fs = std::filesystem;
    fs::path dir = fs::temp_directory_path() / "kinedex_no_asf";
    fs::create_directories(dir);
    std::ofstream(dir / "lonely.amc") << "1\n";
    std::string msg = error_of([&] { read_motion((dir / "lonely.amc").string()); });
    EXPECT_NE(msg.find("lonely.amc: no .asf skeleton"), std::string::npos) << msg;
    msg = error_of([&] { read_motion((dir / "absent.bvh").string()); });
    EXPECT_NE(msg.find("absent.bvh: no such file"), std::string::npos) << msg;
    fs::remove_all(dir);
}

TEST(BadInput, RigWithoutLegsIsRefusedNamingMissingJoints) {
    const std::string text =
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nJOINT Spine\n{\nOFFSET 0 1 "
        "0\n"
        "CHANNELS 3 Zrotation Xrotation Yrotation\nJOINT Head\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation "
        "Yrotation\n"
        "End Site\n{\nOFFSET 0 1 0\n}\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n";
    Motion m = parse_bvh("arms.bvh", text);
    std::string msg = error_of([&] { map_rig(m.skeleton, "arms.bvh"); });
    EXPECT_NE(msg.find("arms.bvh: cannot map the rig"), std::string::npos) << msg;
    EXPECT_NE(msg.find("lhip"), std::string::npos) << msg;
    EXPECT_NE(msg.find("rig joints: Hips Spine Head"), std::string::npos) << msg;
}

}  // namespace
}  // namespace kinedex::test
