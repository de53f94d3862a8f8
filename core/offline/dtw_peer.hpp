// The numerical-similarity peer of the evaluation: subsequence DTW on normalized joint
// positions (root-relative, turned to face +Z, in femur lengths), the approach the 2005
// paper argues against. Same step pattern as the MT distance, for a fair comparison.
#pragma once
#include <array>
#include <vector>

#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/kinematics.hpp"

namespace kinedex {

using PoseVector = std::array<Vec3, kJointCount>;

// Every k-th frame, normalized.
std::vector<PoseVector> normalized_poses(const Poses& poses, float femur, int k);

// Classic DTW cost of a against b (whole to whole), per aligned step.
float pose_dtw(const std::vector<PoseVector>& a, const std::vector<PoseVector>& b);
// Smallest subsequence-DTW distance of template t anywhere in s (free start and end),
// divided by the template length.
float pose_subsequence_distance(const std::vector<PoseVector>& t, const std::vector<PoseVector>& s);

}  // namespace kinedex
