// Relational features (spec §3, §5): generic tests, body-size units, hysteresis, and the
// 31-feature tracker. One tracker serves both paths: offline computation runs the same
// per-frame step over a whole motion, so live and offline values are bit-identical.
#pragma once
#include <array>
#include <vector>

#include "core/feature_names.hpp"
#include "core/joints.hpp"
#include "core/kinematics.hpp"
#include "core/vec3.hpp"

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
BodyUnits rest_body_units(const Skeleton& sk, const RigMap& map);

// Generic relational tests (spec §3), joint arguments in the spec's order.
namespace relational {
// Signed distance of q to the plane through p1, p2, p3, oriented by (p1-p3) x (p2-p3).
inline float plane_distance(Vec3 p1, Vec3 p2, Vec3 p3, Vec3 q) {
    Vec3 n = cross(p1 - p3, p2 - p3);
    float len = norm(n);
    return len > 0 ? dot(n, q - p3) / len : 0.0f;
}
// Distance of q along the direction p1 -> p2, from a plane through p3.
inline float normal_plane_distance(Vec3 p1, Vec3 p2, Vec3 p3, Vec3 q) {
    Vec3 n = p2 - p1;
    float len = norm(n);
    return len > 0 ? dot(n, q - p3) / len : 0.0f;
}
// cos of the angle between a and b (1 when either is zero); angle <= theta <=> cos >= cos(theta).
inline float cos_angle(Vec3 a, Vec3 b) {
    float l = norm(a) * norm(b);
    return l > 0 ? dot(a, b) / l : 1.0f;
}
// angle(a, b) <= theta, given cos(theta) < 0 (an obtuse limit such as 110 or 120 degrees),
// without square roots: cos >= c <=> dot >= 0, or dot^2 <= c^2 |a|^2 |b|^2.
inline bool angle_at_most_obtuse(Vec3 a, Vec3 b, float cos_limit) {
    const float d = dot(a, b);
    return d >= 0 || d * d <= cos_limit * cos_limit * dot(a, a) * dot(b, b);
}
// Squared distance of q from the segment p1-p2 in units of the segment's length (so the
// capsule test is relative to the segment's own per-frame length); ball_i: round cap at p_i,
// otherwise infinite beyond that end. Squared, so no square root on the per-frame path.
// Inline: called two dozen times per frame with constant caps, which then fold away.
inline float capsule_distance2(Vec3 p1, Vec3 p2, Vec3 q, bool ball1, bool ball2) {
    constexpr float kFar = 1e30f;
    const Vec3 r = p2 - p1, a = q - p1;
    const float len2 = dot(r, r);
    if (len2 <= 0) return kFar;
    const float t = dot(r, a);  // |r| times the position of q along the segment
    float d2;
    if (t < 0) {
        if (!ball1) return kFar;
        d2 = dot(a, a);
    } else if (t > len2) {
        if (!ball2) return kFar;
        const Vec3 b = q - p2;
        d2 = dot(b, b);
    } else {
        d2 = dot(a, a) - t * t / len2;  // distance to the line
    }
    return d2 / len2;
}
// q within `radius * |p2 - p1|` of the segment p1-p2 (spec §3.6), for one or many points q:
// the segment's terms are computed once, points outside a sphere around the capsule are
// rejected first (with a margin: the sphere holds the whole capsule), and the test is
// capsule_distance2 <= radius^2 with both sides multiplied by the squared length, so no
// division (sixteen of these a frame for the hand-on-leg features were a fifth of the
// feature time). ball_i: round cap at p_i, otherwise nothing beyond that end.
struct Capsule {
    Vec3 p1, p2, r, mid;
    float len2, limit, bound2;
    bool ball1, ball2;
    Capsule(Vec3 a, Vec3 b, float radius, bool cap1 = true, bool cap2 = true)
        : p1(a),
          p2(b),
          r(b - a),
          mid((a + b) * 0.5f),
          len2(dot(r, r)),
          limit(radius * radius * len2),
          ball1(cap1),
          ball2(cap2) {
        const float reach = 1.01f * (0.5f + radius);  // the capsule lies within reach * |r| of mid
        bound2 = reach * reach * len2;
    }
    bool contains(Vec3 q) const {
        const Vec3 m = q - mid;
        if (dot(m, m) > bound2 || len2 <= 0) return false;
        const Vec3 a = q - p1;
        const float t = dot(r, a);
        if (t < 0) return ball1 && dot(a, a) <= limit;
        if (t > len2) {
            const Vec3 b = q - p2;
            return ball2 && dot(b, b) <= limit;
        }
        return dot(a, a) * len2 - t * t <= limit * len2;
    }
};

// Directional velocity (spec §3.5), for a smoothed relative velocity v of q - p3:
// F_move: along the direction p1 -> p2; F_nmove: along the normal of the plane p1, p2, p3
// (the normal of plane_distance). Unsmoothed per-frame directions, as in the reference.
inline float move_velocity(Vec3 p1, Vec3 p2, Vec3 v) {
    Vec3 n = p2 - p1;
    float len = norm(n);
    return len > 0 ? dot(n, v) / len : 0.0f;
}
inline float nmove_velocity(Vec3 p1, Vec3 p2, Vec3 p3, Vec3 v) {
    Vec3 n = cross(p1 - p3, p2 - p3);
    float len = norm(n);
    return len > 0 ? dot(n, v) / len : 0.0f;
}
// Trailing-window velocity of a point x over k frames at fps: (x(t) - x(t-k)) fs / k.
inline Vec3 trailing_velocity(Vec3 now, Vec3 k_frames_ago, int k, float fps) {
    return k > 0 ? (now - k_frames_ago) * (fps / static_cast<float>(k)) : Vec3{};
}

inline bool touches(Vec3 p1, Vec3 p2, Vec3 q, float radius, bool ball1, bool ball2) {
    return Capsule(p1, p2, radius, ball1, ball2).contains(q);
}
}  // namespace relational

// Velocity window of the 100 ms features at a sampling rate: max(1, ceil(0.1 fs)).
int velocity_window(double fps);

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

private:
    static constexpr int kVelocityJoints = 7;  // rtoes, rankle, ltoes, lankle, rfingers, lfingers, root
    static constexpr int kMaxWindow = 64;
    Vec3 speed_input(int slot, const Vec3* joints) const;

    BodyUnits u_;
    float fps_ = 120;
    int window_ = 12;
    int seen_ = 0;
    // Ring buffer of the last window_+1 positions of the velocity joints.
    std::array<std::array<Vec3, kVelocityJoints>, kMaxWindow + 1> history_{};
    FrameCodes state_{};  // hysteresis state of the robust features
};

// A per-frame tracker (constructed from body units and a rate, step(joints) per frame)
// run over every frame of a pose sequence.
template <class Tracker>
auto track_poses(const Poses& poses, const BodyUnits& units) {
    Tracker tracker(units, poses.fps);
    std::vector<decltype(tracker.step(poses.frame(0)))> out(static_cast<std::size_t>(poses.frames));
    for (int f = 0; f < poses.frames; ++f) out[static_cast<std::size_t>(f)] = tracker.step(poses.frame(f));
    return out;
}

// Features of every frame of a pose sequence, in one pass.
std::vector<FrameCodes> compute_features(const Poses& poses, const BodyUnits& units);

}  // namespace kinedex
