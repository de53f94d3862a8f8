// The 31 relational features' tests (spec §5) written once for F = float (one frame, the
// live path) and F = FloatLanes (four frames, one per lane, the offline path and frames
// that queue up live) over core/lane_geometry.hpp, so both give the same bits. Internal to
// features.cpp (and its tests).
#pragma once
#include <cmath>

#include "kinedex/core/runtime/detail/lane_geometry.hpp"
#include "kinedex/core/runtime/features.hpp"

namespace kinedex::feature_tests {

using namespace lanes;

// Which tests hold, feature f as bit f: strict and lenient thresholds of the hysteresis
// features (lower, upper) and the single-threshold mixed features.
template <class F>
struct TestBits {
    Mask<F> strict[2] = {}, lenient[2] = {}, mixed = {};
};

// The velocity joints, in the order of `speed` below.
inline constexpr Joint kVelocityJoints[] = {rtoes, rankle, ltoes, lankle, rfingers, lfingers, root};

template <class F>
TestBits<F> relational_tests(const V3<F>* p, const F* speed, const BodyUnits& u) {
    const float cos110 = std::cos(110.0f * 3.14159265358979f / 180.0f);
    const float cos120 = std::cos(120.0f * 3.14159265358979f / 180.0f);
    TestBits<F> out;
    auto robust = [&](int set, int bit, const Mask<F>& strict, const Mask<F>& lenient) {
        out.strict[set] |= strict & (1 << bit);
        out.lenient[set] |= lenient & (1 << bit);
    };
    auto plain = [&](int bit, const Mask<F>& value) { out.mixed |= value & (1 << bit); };
    auto fast = [&](int i, float threshold) { return gt(speed[i], splat<F>(threshold * threshold)); };
    auto at_least = [&](const F& d, float threshold) { return ge(d, splat<F>(threshold)); };
    auto at_most = [&](const F& d, float threshold) { return le(d, splat<F>(threshold)); };
    const F zero{};

    // ---- lower ----
    // "Foot in front": the plane of spec #1/#2 with its normal turned forward, i.e. the
    // points taken in the opposite order.
    {
        const F dr = plane_distance(p[lhip], p[root], p[lankle], p[rtoes]);
        robust(0, 0, at_least(dr, 0.25f * u.femur_r), ge(dr, zero));
        const F dl = plane_distance(p[rankle], p[root], p[rhip], p[ltoes]);
        robust(0, 1, at_least(dl, 0.25f * u.femur_l), ge(dl, zero));
    }
    {
        // Toes above k femur lengths below the root. #4 uses the left femur (the reference
        // uses the right one: a bug, spec §0).
        const F hr = p[rtoes].y - p[root].y, hl = p[ltoes].y - p[root].y;
        robust(0, 2, ge(hr + splat<F>(1.2f * u.femur_r), zero), ge(hr + splat<F>(1.4f * u.femur_r), zero));
        robust(0, 3, ge(hl + splat<F>(1.2f * u.femur_l), zero), ge(hl + splat<F>(1.4f * u.femur_l), zero));
    }
    // Foot fast: toes and ankle both. The reference uses one threshold (1 fl/s) and no
    // hysteresis (an argument-count bug, spec §0); the intended on 1.25 / off 1.0 fl/s.
    robust(0, 4, fast(0, 1.25f * u.femur_r) & fast(1, 1.25f * u.femur_r), fast(0, u.femur_r) & fast(1, u.femur_r));
    robust(0, 5, fast(2, 1.25f * u.femur_l) & fast(3, 1.25f * u.femur_l), fast(2, u.femur_l) & fast(3, u.femur_l));
    {
        const V3<F> thigh_r = p[rhip] - p[rknee], shank_r = p[rankle] - p[rknee];
        const V3<F> thigh_l = p[lhip] - p[lknee], shank_l = p[lankle] - p[lknee];
        robust(0, 6, angle_at_most_obtuse(thigh_r, shank_r, cos110), angle_at_most_obtuse(thigh_r, shank_r, cos120));
        robust(0, 7, angle_at_most_obtuse(thigh_l, shank_l, cos110), angle_at_most_obtuse(thigh_l, shank_l, cos120));
    }
    {
        const F dr = normal_plane_distance(p[lhip], p[rhip], p[rhip], p[rankle]);
        const F dl = normal_plane_distance(p[rhip], p[lhip], p[lhip], p[lankle]);
        robust(0, 8, at_least(dr, 1.2f * u.hip_width), at_least(dr, 1.0f * u.hip_width));
        robust(0, 9, at_least(dl, 1.2f * u.hip_width), at_least(dl, 1.0f * u.hip_width));
        const F c = normal_plane_distance(p[lhip], p[rhip], p[lhip], p[rankle]) -
                    normal_plane_distance(p[lhip], p[rhip], p[lhip], p[lankle]);
        robust(0, 10, at_most(c, -0.125f * u.hip_width), le(c, zero));
    }

    // ---- upper ----
    {
        const F dr = plane_distance(p[root], p[lshoulder], p[rshoulder], p[rwrist]);
        const F dl = plane_distance(p[root], p[lshoulder], p[rshoulder], p[lwrist]);
        robust(1, 0, at_least(dr, 1.15f * u.humerus_r), at_least(dr, 1.0f * u.humerus_r));
        robust(1, 1, at_least(dl, 1.15f * u.humerus_l), at_least(dl, 1.0f * u.humerus_l));
    }
    {
        const F hr = normal_plane_distance(p[chest], p[neck], p[neck], p[rwrist]);
        const F hl = normal_plane_distance(p[chest], p[neck], p[neck], p[lwrist]);
        robust(1, 2, at_least(hr, 0.15f * u.chest_length), at_least(hr, -1.0f * u.chest_length));
        robust(1, 3, at_least(hl, 0.15f * u.chest_length), at_least(hl, -1.0f * u.chest_length));
    }
    {
        const F sr = normal_plane_distance(p[lshoulder], p[rshoulder], p[rshoulder], p[rwrist]);
        const F sl = normal_plane_distance(p[rshoulder], p[lshoulder], p[lshoulder], p[lwrist]);
        robust(1, 4, at_least(sr, 0.5f * u.shoulder_width), at_least(sr, 0.4f * u.shoulder_width));
        robust(1, 5, at_least(sl, 0.5f * u.shoulder_width), at_least(sl, 0.4f * u.shoulder_width));
    }
    {
        const V3<F> ru = p[rshoulder] - p[relbow], rf = p[rwrist] - p[relbow];
        const V3<F> lu = p[lshoulder] - p[lelbow], lf = p[lwrist] - p[lelbow];
        robust(1, 6, angle_at_most_obtuse(ru, rf, cos110), angle_at_most_obtuse(ru, rf, cos120));
        robust(1, 7, angle_at_most_obtuse(lu, lf, cos110), angle_at_most_obtuse(lu, lf, cos120));
    }
    robust(1, 8, fast(4, 1.25f * u.humerus_r), fast(4, u.humerus_r));
    robust(1, 9, fast(5, 1.25f * u.humerus_l), fast(5, u.humerus_l));
    {
        const F c = normal_plane_distance(p[lshoulder], p[rshoulder], p[lshoulder], p[rwrist]) -
                    normal_plane_distance(p[lshoulder], p[rshoulder], p[lshoulder], p[lwrist]);
        robust(1, 10, at_most(c, -0.125f * u.shoulder_width), le(c, zero));
    }
    {
        // The nearest of the four hand-to-hand tests decides both thresholds.
        const F d2 = min_of(min_of(capsule_distance2(p[rfingers], p[rwrist], p[lfingers]),
                                   capsule_distance2(p[rfingers], p[rwrist], p[lwrist])),
                            min_of(capsule_distance2(p[lfingers], p[lwrist], p[rfingers]),
                                   capsule_distance2(p[lfingers], p[lwrist], p[rwrist])));
        robust(1, 11, at_most(d2, 0.75f * 0.75f), at_most(d2, 1.0f));
    }

    // ---- mixed (single threshold) ----
    const Capsule<F> legs[4] = {{p[lknee], p[lankle], 0.5f},
                                {p[rknee], p[rankle], 0.5f},
                                {p[lankle], p[ltoes], 1.5f},
                                {p[rankle], p[rtoes], 1.5f}};
    auto hand_on_leg = [&](Joint fingers, Joint wrist) {
        Mask<F> on{};
        for (Joint q : {fingers, wrist})
            for (const Capsule<F>& leg : legs) on |= leg.contains(p[q]);
        return on;
    };
    plain(0, hand_on_leg(rfingers, rwrist));
    plain(1, hand_on_leg(lfingers, lwrist));
    plain(2, Capsule<F>(p[neck], p[headtop], 1.0f, false, true).contains(p[rfingers]));
    plain(3, Capsule<F>(p[neck], p[headtop], 1.0f, false, true).contains(p[lfingers]));
    plain(4, Capsule<F>(p[lhip], p[rhip], 1.0f).contains(p[rfingers]));
    plain(5, Capsule<F>(p[lhip], p[rhip], 1.0f).contains(p[lfingers]));
    {
        const V3<F> spine = p[neck] - p[root];
        plain(6, angle_at_most_obtuse(spine, p[lknee] - p[lhip], cos110) &
                     angle_at_most_obtuse(spine, p[rknee] - p[rhip], cos110));
    }
    // Root moving: 1 hl(L)/s over 100 ms. The reference compares with 1 absolute unit/s
    // over 2 frames (spec §0); that is not body-relative, so the intended threshold is used.
    plain(7, fast(6, u.humerus_l));
    return out;
}

}  // namespace kinedex::feature_tests
