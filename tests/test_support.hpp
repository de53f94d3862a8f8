// Helpers shared by the tests: where the real data is, and constructed poses.
#pragma once
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <string>

#include "core/features.hpp"
#include "core/joints.hpp"

namespace kinedex::test {

// ../shared/data beside the repository (or $KINEDEX_DATA); empty when absent.
std::string data_dir();

#define KINEDEX_REQUIRE_DATA()                                                              \
    do {                                                                                    \
        if (::kinedex::test::data_dir().empty())                                            \
            GTEST_SKIP() << "../shared/data is absent: real-data test skipped";             \
    } while (0)

using Pose = std::array<Vec3, kJointCount>;

// A standing T-pose, Y up, facing +Z, left = +X (spec §2.3), in metres.
Pose t_pose();

// Features of a single pose, hysteresis starting from 0 (so strict thresholds decide).
FrameCodes features_of(const Pose& p);
bool bit(const FrameCodes& c, const char* feature);

}  // namespace kinedex::test
