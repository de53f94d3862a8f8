// Relational features (spec §3, §5): body-size units, hysteresis, and the
// 31-feature tracker. One tracker serves both paths: offline computation runs the same
// per-frame step over a whole motion, so live and offline values are bit-identical.
#pragma once
#include <array>
#include <vector>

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
