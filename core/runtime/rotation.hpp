// Elementary rotations, shared by the readers (bone axes) and forward kinematics.
#pragma once
#include <Eigen/Core>

#include "core/runtime/skeleton.hpp"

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

}  // namespace kinedex
