// Relational features (spec §3, §5): generic tests, body-size units, hysteresis, and the
// 31-feature tracker. One tracker serves both paths: offline computation runs the same
// per-frame step over a whole motion, so live and offline values are bit-identical.
#pragma once
#include <array>
#include <vector>

#include "kinedex/core/runtime/detail/lane_geometry.hpp"
#include "kinedex/core/runtime/feature_names.hpp"
#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/kinematics.hpp"
#include "kinedex/core/runtime/rig.hpp"
#include "kinedex/core/runtime/skeleton.hpp"
#include "kinedex/core/runtime/vec3.hpp"

namespace kinedex {

// Body-size units (spec §2.4), from the skeleton's rest pose rather than "frame 1",
// so that a live stream that starts anywhere uses the same thresholds as the index.
struct BodyUnits {
    float humerus_l = 1, humerus_r = 1;  // hl(L), hl(R)
    float shoulder_width = 1;            // sw
    float hip_width = 1;                 // hw
    float femur_l = 1, femur_r = 1;      // fl(L), fl(R)
    float chest_length = 1;              // cl: |chest - neck|
    // Ankle to head top along the right leg and the spine (the 39-feature set's F37).
    float body_length = 1;
};
BodyUnits body_units(const Vec3* standard_joints);
// From the rest pose, except a shoulder width that a folded rest pose (shoulders closer
// than kFoldedRestRatio of what the clavicle bones span) would shrink.
BodyUnits rest_body_units(const Skeleton& sk, const RigMap& map);
inline constexpr float kFoldedRestRatio = 0.6f;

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

// Velocity window of the 100 ms features at a sampling rate: max(1, ceil(0.1 fs)),
// at most kMaxVelocityWindow frames.
int velocity_window(double fps);
inline constexpr int kMaxVelocityWindow = 64;

// Incremental 31-feature computation. Velocities use a causal (trailing) window
// v(t) = (x(t) - x(t-k)) fs / k with k = min(t, w): the same values offline and live,
// lagging the reference's centred filter by about half a window (spec §4, option 1).
class FeatureTracker {
public:
    FeatureTracker() = default;
    FeatureTracker(const BodyUnits& units, double fps) { reset(units, fps); }
    void reset(const BodyUnits& units, double fps);
    // Features of the next frame; no allocation.
    FrameCodes step(const Vec3* joints);
    // Features of the next `count` (1 to kBlock) frames at once, the same as `count` steps
    // (four frames a vector lane each: about a third of the time per frame).
    static constexpr int kBlock = 4;
    void step_block(const Vec3* const* frames, int count, FrameCodes* out);

private:
    static constexpr int kVelocityJoints = 7;  // rtoes, rankle, ltoes, lankle, rfingers, lfingers, root

    BodyUnits u_;
    float fps_ = 120;
    int window_ = 12;
    int seen_ = 0;
    int head_ = 0;  // the next frame's place in the ring (seen_ modulo its size)
    // Ring buffer of the last window_ + kBlock positions of the velocity joints.
    std::array<std::array<Vec3, kVelocityJoints>, kMaxVelocityWindow + kBlock> history_{};
    FrameCodes state_{};  // hysteresis state of the robust features
};

}  // namespace kinedex
