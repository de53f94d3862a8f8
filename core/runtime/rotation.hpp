// Elementary rotations, shared by the readers (bone axes) and forward kinematics.
#pragma once
#include <Eigen/Core>

#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

inline Eigen::Matrix3d axis_rotation(Axis axis, double radians) {
    const double c = std::cos(radians), s = std::sin(radians);
    Eigen::Matrix3d r;
    switch (axis) {
        case Axis::x:
            r << 1, 0, 0, 0, c, -s, 0, s, c;
            break;
        case Axis::y:
            r << c, 0, s, 0, 1, 0, -s, 0, c;
            break;
        case Axis::z:
            r << c, -s, 0, s, c, 0, 0, 0, 1;
            break;
    }
    return r;
}

// A node's rotation relative to its parent for a frame's channel values (none: the rest
// pose): its channels' rotations in order, and for an ASF bone conjugated by the bone's own
// axes (C M C^T). Forward kinematics, the suit's device frames and the VMC sender share it.
inline Eigen::Matrix3d local_rotation(const SkeletonNode& n, const float* channels) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    if (channels)
        for (const auto& r : n.rotation) m = m * axis_rotation(r.axis, channels[r.channel]);
    if (n.bone_end) m = n.axis * m * n.axis.transpose();
    return m;
}

}  // namespace kinedex
