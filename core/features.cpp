#include "core/features.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "core/feature_tests.hpp"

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
    window_ = std::min(velocity_window(fps), kMaxVelocityWindow);
    seen_ = 0;
    state_ = {};
}

namespace {

using feature_tests::V3;

// Hysteresis (spec §3.8), every feature of a set at once: on when the strict test holds,
// stays on until even the lenient one fails.
inline FeatureCode hysteresis(FeatureCode& state, int strict, int lenient) {
    state = static_cast<FeatureCode>((state & lenient) | (~state & strict));
    return state;
}

inline FrameCodes codes_of(FrameCodes& state, int strict_lower, int lenient_lower, int strict_upper, int lenient_upper,
                           int mixed) {
    return {hysteresis(state[0], strict_lower, lenient_lower), hysteresis(state[1], strict_upper, lenient_upper),
            static_cast<FeatureCode>(mixed)};
}

}  // namespace

FrameCodes FeatureTracker::step(const Vec3* p) {
    // Velocities over the trailing window.
    const int slot = seen_ % (window_ + 1);
    for (int i = 0; i < kVelocityJoints; ++i) history_[slot][i] = p[feature_tests::kVelocityJoints[i]];
    const int k = std::min(seen_, window_);
    const int old = (seen_ - k) % (window_ + 1);
    const float factor = k > 0 ? fps_ / static_cast<float>(k) : 0.0f;
    float speed[kVelocityJoints];
    for (int i = 0; i < kVelocityJoints; ++i) {
        speed[i] =
            feature_tests::speed2(feature_tests::of(history_[slot][i]), feature_tests::of(history_[old][i]), factor);
    }
    ++seen_;
    V3<float> joints[kJointCount];
    for (std::size_t j = 0; j < kJointCount; ++j) joints[j] = feature_tests::of(p[j]);
    const auto t = feature_tests::relational_tests<float>(joints, speed, u_);
    return codes_of(state_, t.strict[0], t.lenient[0], t.strict[1], t.lenient[1], t.mixed);
}

// Four frames at a time, one per lane, in the same operations as FeatureTracker::step
// (feature_tests.hpp), so the codes are bit for bit the live ones; the hysteresis then
// runs frame by frame.
std::vector<FrameCodes> compute_features(const Poses& poses, const BodyUnits& units) {
    using F = FloatLanes;
    constexpr int W = 4;
    constexpr int kFloats = static_cast<int>(kJointCount) * 3;
    static_assert(sizeof(F) == W * sizeof(float) && kFloats % W == 0);
    std::vector<FrameCodes> out(static_cast<std::size_t>(poses.frames));
    const int window = std::min(velocity_window(poses.fps), kMaxVelocityWindow);
    const auto fps = static_cast<float>(poses.fps);
    FrameCodes state{};
    for (int f0 = 0; f0 < poses.frames; f0 += W) {
        const int count = std::min(W, poses.frames - f0);
        // The block's joints, transposed so that lane l holds frame f0 + l (the last frame
        // repeated past the end).
        const float* rows[W];
        for (int l = 0; l < W; ++l) rows[l] = reinterpret_cast<const float*>(poses.frame(f0 + std::min(l, count - 1)));
        alignas(16) float lanes[kFloats][W];
        for (int c = 0; c < kFloats; c += W) {
            __m128 r0 = _mm_loadu_ps(rows[0] + c), r1 = _mm_loadu_ps(rows[1] + c), r2 = _mm_loadu_ps(rows[2] + c),
                   r3 = _mm_loadu_ps(rows[3] + c);
            _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
            _mm_store_ps(lanes[c], r0), _mm_store_ps(lanes[c + 1], r1), _mm_store_ps(lanes[c + 2], r2),
                _mm_store_ps(lanes[c + 3], r3);
        }
        V3<F> joints[kJointCount];
        for (std::size_t j = 0; j < kJointCount; ++j)
            joints[j] = {*reinterpret_cast<const F*>(lanes[3 * j]), *reinterpret_cast<const F*>(lanes[3 * j + 1]),
                         *reinterpret_cast<const F*>(lanes[3 * j + 2])};
        // Velocities: frame f against frame f - k, k = min(f, window), as the tracker's ring.
        F speed[std::size(feature_tests::kVelocityJoints)];
        F factor{};
        const Vec3* then[W];
        for (int l = 0; l < W; ++l) {
            const int f = f0 + std::min(l, count - 1), k = std::min(f, window);
            factor[l] = k > 0 ? fps / static_cast<float>(k) : 0.0f;
            then[l] = poses.frame(f - k);
        }
        for (std::size_t i = 0; i < std::size(feature_tests::kVelocityJoints); ++i) {
            const Joint j = feature_tests::kVelocityJoints[i];
            const V3<F> old = {F{then[0][j].x, then[1][j].x, then[2][j].x, then[3][j].x},
                               F{then[0][j].y, then[1][j].y, then[2][j].y, then[3][j].y},
                               F{then[0][j].z, then[1][j].z, then[2][j].z, then[3][j].z}};
            speed[i] = feature_tests::speed2<F>(joints[j], old, factor);
        }
        const auto t = feature_tests::relational_tests<F>(joints, speed, units);
        for (int l = 0; l < count; ++l)
            out[static_cast<std::size_t>(f0 + l)] =
                codes_of(state, t.strict[0][l], t.lenient[0][l], t.strict[1][l], t.lenient[1][l], t.mixed[l]);
    }
    return out;
}

}  // namespace kinedex
