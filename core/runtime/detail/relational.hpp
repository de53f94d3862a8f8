// The generic relational tests (spec §3) of one frame, computed as the lane code computes
// them (lane_geometry.hpp), for the 39 features' tracker and the tests. Private to
// core/runtime.
#pragma once
#include "kinedex/core/runtime/detail/lane_geometry.hpp"
#include "kinedex/core/runtime/vec3.hpp"

namespace kinedex {

// Generic relational tests (spec §3), joint arguments in the spec's order: one frame's
// values, computed as the lane code computes them (core/lane_geometry.hpp).
namespace relational {
// Signed distance of q to the plane through p1, p2, p3, oriented by (p1-p3) x (p2-p3).
inline float plane_distance(Vec3 p1, Vec3 p2, Vec3 p3, Vec3 q) {
    return lanes::plane_distance(lanes::of(p1), lanes::of(p2), lanes::of(p3), lanes::of(q));
}
// Distance of q along the direction p1 -> p2, from a plane through p3.
inline float normal_plane_distance(Vec3 p1, Vec3 p2, Vec3 p3, Vec3 q) {
    return lanes::normal_plane_distance(lanes::of(p1), lanes::of(p2), lanes::of(p3), lanes::of(q));
}
// cos of the angle between a and b (1 when either is zero); angle <= theta <=> cos >= cos(theta).
inline float cos_angle(Vec3 a, Vec3 b) {
    float l = norm(a) * norm(b);
    return l > 0 ? dot(a, b) / l : 1.0f;
}
// angle(a, b) <= theta, given cos(theta) < 0 (an obtuse limit such as 110 or 120 degrees).
inline bool angle_at_most_obtuse(Vec3 a, Vec3 b, float cos_limit) {
    return lanes::angle_at_most_obtuse(lanes::of(a), lanes::of(b), cos_limit) != 0;
}
// Directional velocity (spec §3.5), for a smoothed relative velocity v of q - p3:
// F_move: along the direction p1 -> p2; F_nmove: along the normal of the plane p1, p2, p3
// (the normal of plane_distance). Unsmoothed per-frame directions, as in the reference.
inline float move_velocity(Vec3 p1, Vec3 p2, Vec3 v) {
    return lanes::along(lanes::of(p2) - lanes::of(p1), lanes::of(v));
}
inline float nmove_velocity(Vec3 p1, Vec3 p2, Vec3 p3, Vec3 v) {
    const lanes::V3<float> a = lanes::of(p1), b = lanes::of(p2), c = lanes::of(p3);
    return lanes::along(lanes::cross(a - c, b - c), lanes::of(v));
}
// Trailing-window velocity of a point x over k frames at fps: (x(t) - x(t-k)) fs / k.
inline Vec3 trailing_velocity(Vec3 now, Vec3 k_frames_ago, int k, float fps) {
    return k > 0 ? (now - k_frames_ago) * (fps / static_cast<float>(k)) : Vec3{};
}

}  // namespace relational

}  // namespace kinedex
