// Geometry written once for F = float (one frame) and F = FloatLanes (four frames, one
// per vector lane), in the same IEEE operations in the same order, so both give the same
// bits (as forward kinematics does, see sincos.hpp): the relational tests of spec §3 and
// the masks they yield. Branches become selects; a division whose guard fails divides by 1
// and is not selected. GCC vector extensions, SSE where there is SSE.
#pragma once
#if defined(__SSE__)
#include <immintrin.h>
#endif

#include <cmath>
#include <type_traits>

#include "kinedex/core/runtime/sincos.hpp"
#include "kinedex/core/runtime/vec3.hpp"

namespace kinedex::lanes {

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
// Which lanes of a mask are set, lane l as bit l.
inline unsigned lane_bits(const IntLanes& m) {
#if defined(__SSE__)
    return static_cast<unsigned>(_mm_movemask_ps(reinterpret_cast<__m128>(m)));
#else
    unsigned bits = 0;
    for (int l = 0; l < 4; ++l) bits |= (m[l] != 0 ? 1u : 0u) << l;
    return bits;
#endif
}
// Whether a test holds in any lane (for skipping work no lane needs).
template <class F>
inline bool any(const Mask<F>& m) {
    if constexpr (std::is_same_v<F, float>)
        return m != 0;
    else
        return lane_bits(m) != 0;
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
// angle(a, b) <= theta, given cos(theta) < 0 (an obtuse limit such as 110 or 120 degrees),
// without square roots: cos >= c <=> dot >= 0, or dot^2 <= c^2 |a|^2 |b|^2.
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

}  // namespace kinedex::lanes
