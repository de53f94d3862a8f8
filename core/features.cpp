#include "core/features.hpp"

#include <algorithm>
#include <cmath>

namespace kinedex {

using namespace relational;

BodyUnits body_units(const Vec3* p) {
    BodyUnits u;
    u.humerus_l = distance(p[lshoulder], p[lelbow]);
    u.humerus_r = distance(p[rshoulder], p[relbow]);
    u.shoulder_width = distance(p[lshoulder], p[rshoulder]);
    u.hip_width = distance(p[lhip], p[rhip]);
    u.femur_l = distance(p[lknee], p[lhip]);
    u.femur_r = distance(p[rknee], p[rhip]);
    u.chest_length = distance(p[chest], p[neck]);
    u.body_length = distance(p[rankle], p[rknee]) + distance(p[rknee], p[rhip]) + distance(p[root], p[belly]) +
                    distance(p[belly], p[chest]) + distance(p[chest], p[neck]) + distance(p[neck], p[head]) +
                    distance(p[head], p[headtop]);
    return u;
}

BodyUnits rest_body_units(const Skeleton& sk, const RigMap& map) {
    FkPlan plan(sk, map, false);
    std::array<Vec3, kJointCount> rest;
    plan.run(nullptr, rest.data());
    return body_units(rest.data());
}

int velocity_window(double fps) {
    return std::max(1, static_cast<int>(std::ceil(fps / 10.0 - 1e-9)));
}

void FeatureTracker::reset(const BodyUnits& units, double fps) {
    u_ = units;
    fps_ = static_cast<float>(fps);
    window_ = std::min(velocity_window(fps), kMaxWindow);
    seen_ = 0;
    state_ = {};
}

namespace {

// Hysteresis (spec §3.8): on when the strict test holds, off when even the lenient fails.
inline void robust(FeatureCode& state, FeatureCode& out, int bit, bool strict, bool lenient) {
    const FeatureCode m = static_cast<FeatureCode>(1u << bit);
    const bool on = (state & m) ? lenient : strict;
    state = on ? (state | m) : (state & ~m);
    out = on ? (out | m) : out;
}

inline void plain(FeatureCode& out, int bit, bool value) {
    if (value) out = static_cast<FeatureCode>(out | (1u << bit));
}

const float kCos110 = std::cos(110.0f * 3.14159265358979f / 180.0f);
const float kCos120 = std::cos(120.0f * 3.14159265358979f / 180.0f);

}  // namespace

FrameCodes FeatureTracker::step(const Vec3* p) {
    // Velocities over the trailing window.
    const int slot = seen_ % (window_ + 1);
    const Joint vj[kVelocityJoints] = {rtoes, rankle, ltoes, lankle, rfingers, lfingers, root};
    for (int i = 0; i < kVelocityJoints; ++i) history_[slot][i] = p[vj[i]];
    const int k = std::min(seen_, window_);
    std::array<float, kVelocityJoints> speed2{};  // squared speed
    if (k > 0) {
        const int old = (seen_ - k) % (window_ + 1);
        for (int i = 0; i < kVelocityJoints; ++i) {
            const Vec3 v = trailing_velocity(history_[slot][i], history_[old][i], k, fps_);
            speed2[i] = dot(v, v);
        }
    }
    ++seen_;
    auto fast = [&](int i, float threshold) { return speed2[i] > threshold * threshold; };

    FrameCodes out{};
    FeatureCode& lo = out[0];
    FeatureCode& up = out[1];
    FeatureCode& mx = out[2];
    FeatureCode& slo = state_[0];
    FeatureCode& sup = state_[1];

    // ---- lower ----
    // "Foot in front": the plane of spec #1/#2 with its normal turned forward, i.e. the
    // points taken in the opposite order.
    {
        float d = plane_distance(p[lhip], p[root], p[lankle], p[rtoes]);
        robust(slo, lo, 0, d >= 0.25f * u_.femur_r, d >= 0.0f);
        d = plane_distance(p[rankle], p[root], p[rhip], p[ltoes]);
        robust(slo, lo, 1, d >= 0.25f * u_.femur_l, d >= 0.0f);
    }
    {
        // Toes above k femur lengths below the root. #4 uses the left femur (the reference
        // uses the right one: a bug, spec §0).
        float hr = p[rtoes].y - p[root].y, hl = p[ltoes].y - p[root].y;
        robust(slo, lo, 2, hr + 1.2f * u_.femur_r >= 0, hr + 1.4f * u_.femur_r >= 0);
        robust(slo, lo, 3, hl + 1.2f * u_.femur_l >= 0, hl + 1.4f * u_.femur_l >= 0);
    }
    // Foot fast: toes and ankle both. The reference uses one threshold (1 fl/s) and no
    // hysteresis (an argument-count bug, spec §0); the intended on 1.25 / off 1.0 fl/s.
    robust(slo, lo, 4, fast(0, 1.25f * u_.femur_r) && fast(1, 1.25f * u_.femur_r),
           fast(0, u_.femur_r) && fast(1, u_.femur_r));
    robust(slo, lo, 5, fast(2, 1.25f * u_.femur_l) && fast(3, 1.25f * u_.femur_l),
           fast(2, u_.femur_l) && fast(3, u_.femur_l));
    {
        const Vec3 rt = p[rhip] - p[rknee], rs = p[rankle] - p[rknee];
        const Vec3 lt = p[lhip] - p[lknee], ls = p[lankle] - p[lknee];
        robust(slo, lo, 6, angle_at_most_obtuse(rt, rs, kCos110), angle_at_most_obtuse(rt, rs, kCos120));
        robust(slo, lo, 7, angle_at_most_obtuse(lt, ls, kCos110), angle_at_most_obtuse(lt, ls, kCos120));
    }
    {
        float dr = normal_plane_distance(p[lhip], p[rhip], p[rhip], p[rankle]);
        float dl = normal_plane_distance(p[rhip], p[lhip], p[lhip], p[lankle]);
        robust(slo, lo, 8, dr >= 1.2f * u_.hip_width, dr >= 1.0f * u_.hip_width);
        robust(slo, lo, 9, dl >= 1.2f * u_.hip_width, dl >= 1.0f * u_.hip_width);
        float c = normal_plane_distance(p[lhip], p[rhip], p[lhip], p[rankle]) -
                  normal_plane_distance(p[lhip], p[rhip], p[lhip], p[lankle]);
        robust(slo, lo, 10, c <= -0.125f * u_.hip_width, c <= 0.0f);
    }

    // ---- upper ----
    {
        float dr = plane_distance(p[root], p[lshoulder], p[rshoulder], p[rwrist]);
        float dl = plane_distance(p[root], p[lshoulder], p[rshoulder], p[lwrist]);
        robust(sup, up, 0, dr >= 1.15f * u_.humerus_r, dr >= 1.0f * u_.humerus_r);
        robust(sup, up, 1, dl >= 1.15f * u_.humerus_l, dl >= 1.0f * u_.humerus_l);
    }
    {
        float hr = normal_plane_distance(p[chest], p[neck], p[neck], p[rwrist]);
        float hl = normal_plane_distance(p[chest], p[neck], p[neck], p[lwrist]);
        robust(sup, up, 2, hr >= 0.15f * u_.chest_length, hr >= -1.0f * u_.chest_length);
        robust(sup, up, 3, hl >= 0.15f * u_.chest_length, hl >= -1.0f * u_.chest_length);
    }
    {
        float sr = normal_plane_distance(p[lshoulder], p[rshoulder], p[rshoulder], p[rwrist]);
        float sl = normal_plane_distance(p[rshoulder], p[lshoulder], p[lshoulder], p[lwrist]);
        robust(sup, up, 4, sr >= 0.5f * u_.shoulder_width, sr >= 0.4f * u_.shoulder_width);
        robust(sup, up, 5, sl >= 0.5f * u_.shoulder_width, sl >= 0.4f * u_.shoulder_width);
    }
    {
        const Vec3 ru = p[rshoulder] - p[relbow], rf = p[rwrist] - p[relbow];
        const Vec3 lu = p[lshoulder] - p[lelbow], lf = p[lwrist] - p[lelbow];
        robust(sup, up, 6, angle_at_most_obtuse(ru, rf, kCos110), angle_at_most_obtuse(ru, rf, kCos120));
        robust(sup, up, 7, angle_at_most_obtuse(lu, lf, kCos110), angle_at_most_obtuse(lu, lf, kCos120));
    }
    robust(sup, up, 8, fast(4, 1.25f * u_.humerus_r), fast(4, u_.humerus_r));
    robust(sup, up, 9, fast(5, 1.25f * u_.humerus_l), fast(5, u_.humerus_l));
    {
        float c = normal_plane_distance(p[lshoulder], p[rshoulder], p[lshoulder], p[rwrist]) -
                  normal_plane_distance(p[lshoulder], p[rshoulder], p[lshoulder], p[lwrist]);
        robust(sup, up, 10, c <= -0.125f * u_.shoulder_width, c <= 0.0f);
    }
    {
        // The nearest of the four hand-to-hand tests decides both thresholds.
        const float d2 = std::min(std::min(capsule_distance2(p[rfingers], p[rwrist], p[lfingers], true, true),
                                           capsule_distance2(p[rfingers], p[rwrist], p[lwrist], true, true)),
                                  std::min(capsule_distance2(p[lfingers], p[lwrist], p[rfingers], true, true),
                                           capsule_distance2(p[lfingers], p[lwrist], p[rwrist], true, true)));
        robust(sup, up, 11, d2 <= 0.75f * 0.75f, d2 <= 1.0f);
    }

    // ---- mixed (single threshold) ----
    const Capsule legs[4] = {{p[lknee], p[lankle], 0.5f},
                             {p[rknee], p[rankle], 0.5f},
                             {p[lankle], p[ltoes], 1.5f},
                             {p[rankle], p[rtoes], 1.5f}};
    auto hand_on_leg = [&](Joint fingers, Joint wrist) {
        for (Joint q : {fingers, wrist})
            for (const Capsule& leg : legs)
                if (leg.contains(p[q])) return true;
        return false;
    };
    plain(mx, 0, hand_on_leg(rfingers, rwrist));
    plain(mx, 1, hand_on_leg(lfingers, lwrist));
    plain(mx, 2, touches(p[neck], p[headtop], p[rfingers], 1.0f, false, true));
    plain(mx, 3, touches(p[neck], p[headtop], p[lfingers], 1.0f, false, true));
    plain(mx, 4, touches(p[lhip], p[rhip], p[rfingers], 1.0f, true, true));
    plain(mx, 5, touches(p[lhip], p[rhip], p[lfingers], 1.0f, true, true));
    {
        Vec3 spine = p[neck] - p[root];
        plain(mx, 6,
              angle_at_most_obtuse(spine, p[lknee] - p[lhip], kCos110) &&
                  angle_at_most_obtuse(spine, p[rknee] - p[rhip], kCos110));
    }
    // Root moving: 1 hl(L)/s over 100 ms. The reference compares with 1 absolute unit/s
    // over 2 frames (spec §0); that is not body-relative, so the intended threshold is used.
    plain(mx, 7, fast(6, u_.humerus_l));
    return out;
}

std::vector<FrameCodes> compute_features(const Poses& poses, const BodyUnits& units) {
    return track_poses<FeatureTracker>(poses, units);
}

}  // namespace kinedex
