// Helpers shared by the tests: where the real data is, and constructed poses.
#pragma once
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex::test {

// ../shared/data beside the repository (or $KINEDEX_DATA); empty when absent.
std::string data_dir();

#define KINEDEX_REQUIRE_DATA()                                                                                       \
    do {                                                                                                             \
        if (::kinedex::test::data_dir().empty()) GTEST_SKIP() << "../shared/data is absent: real-data test skipped"; \
    } while (0)

using Pose = std::array<Vec3, kJointCount>;

// A standing T-pose, Y up, facing +Z, left = +X (spec §2.3), in metres.
Pose t_pose();

// A rigid placement: turned by `yaw` radians about the vertical through the origin (+ from
// +z towards +x, the T-pose's left), scaled, then moved.
struct Placement {
    float yaw = 0, scale = 1;
    Vec3 offset;
    Vec3 operator()(Vec3 p) const;
    Pose operator()(const Pose& p) const;
};
// The placements every expectation of a relational feature must survive: as placed, turned
// and moved, turned and enlarged, turned about and shrunk.
extern const Placement kPlacements[4];

// Features of a single pose, hysteresis starting from 0 (so strict thresholds decide).
FrameCodes features_of(const Pose& p);
bool bit(const FrameCodes& c, const char* feature);

// Random feature streams with few distinct codes (so that queries find many hits), and
// runs of the 39 features, of 50 to 449 frames each.
std::vector<MotionFeatures> random_motions(std::mt19937& rng, int count);

// A motion mapped as the sim's rig: its poses, body units and every feature an index
// stores (the set-up of each feature set's index test).
struct IndexedMotion {
    Poses poses;
    BodyUnits units;
    MotionFeatures features;
};
IndexedMotion indexed_motion(const Motion& motion, const std::string& name);

// A folder for scratch files, one per name and process (NAME_PID in the temp folder),
// made on first use and removed when the tests end.
std::filesystem::path scratch_dir(const std::string& name);

// `kinedex ARGS` run to its end: exit status, stdout, stderr.
struct CliRun {
    int status;
    std::string out, err;
};
CliRun run_kinedex(const std::string& args);

// The message of the InputError that f throws, "" when it throws none.
std::string error_of(const std::function<void()>& f);

// A pattern's motion template or segment pattern (the test fails on the other kind).
// The pattern learn writes (LearnTemplateJob, its defaults) from clips each marked with its
// performer and as an example (true) or a negative: who[i] for columns[i]; learn's choice
// in `choice`.
Pattern learn_marked(const std::string& name, const std::vector<ClipColumns>& columns,
                     const std::vector<std::pair<std::string, bool>>& who, LearnChoice& choice);

inline MotionTemplate& tmpl(Pattern& p) {
    return std::get<MotionTemplate>(p.body);
}
inline const MotionTemplate& tmpl(const Pattern& p) {
    return std::get<MotionTemplate>(p.body);
}
inline SegmentPattern& segs(Pattern& p) {
    return std::get<SegmentPattern>(p.body);
}
inline const SegmentPattern& segs(const Pattern& p) {
    return std::get<SegmentPattern>(p.body);
}

}  // namespace kinedex::test
