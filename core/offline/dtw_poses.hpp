// Joint positions prepared as users of GRT's DTW classifier prepare them (docs/design.md,
// "The DTW peer"): the series the DTW classifier (dtw_classifier.hpp) reads.
#pragma once
#include "kinedex/core/offline/dtw_classifier.hpp"
#include "kinedex/core/offline/poses.hpp"

namespace kinedex {

// Frames [first, end) of poses (end -1: to the last), every decimation_for(fps)-th (30 Hz)
// from first; each frame's 24 standard joints relative to the root, turned about the
// vertical so that the hip axis (right hip to left hip) points along +X, and divided by
// `height` (the skeleton's: BodyUnits::body_length). 72 values a frame, joint by joint.
TimeSeries dtw_pose_series(const Poses& poses, float height, int first = 0, int end = -1);

}  // namespace kinedex
