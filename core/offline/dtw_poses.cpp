#include "kinedex/core/offline/dtw_poses.hpp"

#include <cassert>
#include <cmath>

#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/vec3.hpp"

namespace kinedex {

TimeSeries dtw_pose_series(const Poses& poses, float height, int first, int end) {
    if (end < 0) end = poses.frames;
    assert(height > 0 && first >= 0 && first < end && end <= poses.frames);
    const int k = decimation_for(poses.fps);
    TimeSeries out;
    out.dims = 3 * kJointCount;
    out.values.reserve(static_cast<std::size_t>((end - first + k - 1) / k) * out.dims);
    for (int f = first; f < end; f += k) {
        const Vec3* p = poses.frame(f);
        const Vec3 side = p[lhip] - p[rhip];
        const double len = std::hypot(static_cast<double>(side.x), static_cast<double>(side.z));
        const double c = len > 0 ? side.x / len : 1, s = len > 0 ? side.z / len : 0;  // turns side onto +X
        for (std::size_t j = 0; j < kJointCount; ++j) {
            const Vec3 d = p[j] - p[root];
            out.values.push_back((c * d.x + s * d.z) / height);
            out.values.push_back(static_cast<double>(d.y) / height);
            out.values.push_back((-s * d.x + c * d.z) / height);
        }
    }
    return out;
}

}  // namespace kinedex
