// Rotations as unit quaternions of floats, w first, for the sources that receive them and
// the senders that write them: the product, the conjugate, a vector rotated.
#pragma once
#include <array>

namespace kinedex::quaternion {

using Quat = std::array<float, 4>;  // w, x, y, z
using Vec = std::array<float, 3>;

// a then b applied to a vector is multiply(a, b) (Hamilton's product).
inline Quat multiply(const Quat& a, const Quat& b) {
    return {
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
inline Quat conjugate(const Quat& q) {
    return {q[0], -q[1], -q[2], -q[3]};
}
// v turned by the unit quaternion q (q v q*).
inline Vec rotate(const Quat& q, const Vec& v) {
    const Quat p = multiply(multiply(q, {0, v[0], v[1], v[2]}), conjugate(q));
    return {p[1], p[2], p[3]};
}

}  // namespace kinedex::quaternion
