// The 31 relational tests written once for F = float (one frame, the live path) and for
// F = FloatLanes (four frames, one per lane, the offline path), in the same IEEE
// operations in the same order, so both give the same bits (as forward kinematics does,
// see sincos.hpp). Branches become selects; a division whose guard fails divides by 1 and
// is not selected. Internal to features.cpp (and its tests).
#pragma once
#if defined(__SSE__)
#include <immintrin.h>
#endif

#include <cmath>
#include <type_traits>

#include "core/features.hpp"
#include "core/sincos.hpp"

namespace kinedex::feature_tests {

template <class F>
using Mask = IntLanesFor<F>;  // all bits set where a test holds

template <class F>
inline F splat(float s) {
    if constexpr (std::is_same_v<F, float>)
        return s;
    else
        return F{} + s;
}
template <class F>
inline F sqrt_of(const F& x) {
    if constexpr (std::is_same_v<F, float>)
        return std::sqrt(x);
    else {
#if defined(__SSE__)
        return reinterpret_cast<F>(_mm_sqrt_ps(reinterpret_cast<__m128>(x)));
#else
        F out;
        for (int l = 0; l < 4; ++l) out[l] = std::sqrt(x[l]);
        return out;
#endif
    }
}
template <class F>
inline Mask<F> lt(const F& a, const F& b) {
    if constexpr (std::is_same_v<F, float>)
        return -static_cast<int>(a < b);
    else
        return a < b;
}
template <class F>
inline Mask<F> le(const F& a, const F& b) {
    if constexpr (std::is_same_v<F, float>)
        return -static_cast<int>(a <= b);
    else
        return a <= b;
}
template <class F>
inline Mask<F> gt(const F& a, const F& b) {
    return lt(b, a);
}
template <class F>
inline Mask<F> ge(const F& a, const F& b) {
    return le(b, a);
}
template <class F>
inline F select(const Mask<F>& m, const F& a, const F& b) {
    return m ? a : b;
}
// Whether a test holds in any lane (for skipping work no lane needs).
template <class F>
inline bool any(const Mask<F>& m) {
    if constexpr (std::is_same_v<F, float>)
        return m != 0;
    else {
#if defined(__SSE__)
        return _mm_movemask_ps(reinterpret_cast<__m128>(m)) != 0;
#else
        return (m[0] | m[1] | m[2] | m[3]) != 0;
#endif
    }
}
template <class F>
inline F min_of(const F& a, const F& b) {  // std::min's choice: a unless b < a
    return select<F>(lt(b, a), b, a);
}

template <class F>
struct V3 {
    F x, y, z;
};
template <class F>
inline V3<F> operator+(const V3<F>& a, const V3<F>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class F>
inline V3<F> operator-(const V3<F>& a, const V3<F>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class F>
inline V3<F> operator*(const V3<F>& a, const F& s) {
    return {a.x * s, a.y * s, a.z * s};
}
template <class F>
inline F dot(const V3<F>& a, const V3<F>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class F>
inline V3<F> cross(const V3<F>& a, const V3<F>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// n . v / |n|, 0 when n is zero (spec §3's plane and direction tests).
template <class F>
inline F along(const V3<F>& n, const V3<F>& v) {
    const F len = sqrt_of(dot(n, n)), zero{};
    const Mask<F> ok = gt(len, zero);
    return select<F>(ok, dot(n, v) / select<F>(ok, len, splat<F>(1.0f)), zero);
}
inline V3<float> of(const Vec3& v) {
    return {v.x, v.y, v.z};
}

template <class F>
inline F plane_distance(const V3<F>& p1, const V3<F>& p2, const V3<F>& p3, const V3<F>& q) {
    return along(cross(p1 - p3, p2 - p3), q - p3);
}
template <class F>
inline F normal_plane_distance(const V3<F>& p1, const V3<F>& p2, const V3<F>& p3, const V3<F>& q) {
    return along(p2 - p1, q - p3);
}
// angle(a, b) <= theta for an obtuse theta, as relational::angle_at_most_obtuse.
template <class F>
inline Mask<F> angle_at_most_obtuse(const V3<F>& a, const V3<F>& b, float cos_limit) {
    const F d = dot(a, b);
    return ge(d, F{}) | le(d * d, splat<F>(cos_limit * cos_limit) * dot(a, a) * dot(b, b));
}
// Squared distance of q from the segment p1-p2 in units of the segment's length (so the
// capsule test is relative to the segment's own per-frame length); cap_i: round cap at
// p_i, otherwise far beyond that end. Squared, so no square root on the per-frame path.
template <class F>
inline F capsule_distance2(const V3<F>& p1, const V3<F>& p2, const V3<F>& q, bool cap1 = true, bool cap2 = true) {
    const V3<F> r = p2 - p1, a = q - p1, b = q - p2;
    const F len2 = dot(r, r), t = dot(r, a), aa = dot(a, a);
    const Mask<F> ok = gt(len2, F{}), before = lt(t, F{}), after = ~before & gt(t, len2);
    const F safe = select<F>(ok, len2, splat<F>(1.0f));
    const F d2 = select<F>(before, aa, select<F>(after, dot(b, b), aa - t * t / safe));
    const Mask<F> open = (before & (cap1 ? 0 : -1)) | (after & (cap2 ? 0 : -1));
    return select<F>(ok & ~open, d2 / safe, splat<F>(1e30f));
}
// q within `radius * |p2 - p1|` of the segment p1-p2 (spec §3.6), for one or many points q:
// the segment's terms are computed once, points outside a sphere around the capsule are
// rejected (with a margin: the sphere holds the whole capsule), and the test is
// capsule_distance2 <= radius^2 with both sides multiplied by the squared length, so no
// division. cap_i: round cap at p_i, otherwise nothing beyond that end.
template <class F>
struct Capsule {
    V3<F> p1, p2, r, mid;
    F len2, limit, bound2;
    Mask<F> ball1, ball2;
    Capsule(const V3<F>& a, const V3<F>& b, float radius, bool cap1 = true, bool cap2 = true)
        : p1(a), p2(b), r(b - a), mid((a + b) * splat<F>(0.5f)), len2(dot(r, r)) {
        limit = splat<F>(radius * radius) * len2;
        const float reach = 1.01f * (0.5f + radius);
        bound2 = splat<F>(reach * reach) * len2;
        ball1 = Mask<F>{} - (cap1 ? 1 : 0);
        ball2 = Mask<F>{} - (cap2 ? 1 : 0);
    }
    Mask<F> contains(const V3<F>& q) const {
        const V3<F> m = q - mid;
        const Mask<F> near = ~gt(dot(m, m), bound2) & ~le(len2, F{});
        if (!any<F>(near)) return near;  // mostly so: a hand is rarely near a leg
        const V3<F> a = q - p1, b = q - p2;
        const F t = dot(r, a), aa = dot(a, a);
        const Mask<F> before = lt(t, F{}), beyond = ~before & gt(t, len2), within = ~before & ~gt(t, len2);
        return near & ((before & ball1 & le(aa, limit)) | (beyond & ball2 & le(dot(b, b), limit)) |
                       (within & le(aa * len2 - t * t, limit * len2)));
    }
};

// Trailing-window squared speed: |(now - old) fs / k|^2, factor = fs / k (0 for k = 0).
template <class F>
inline F speed2(const V3<F>& now, const V3<F>& old, const F& factor) {
    const V3<F> v = (now - old) * factor;
    return dot(v, v);
}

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
