#include "kinedex/core/runtime/features.hpp"

#if defined(__SSE__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <iterator>

#include "kinedex/core/runtime/detail/feature_tests.hpp"
#include "kinedex/core/runtime/detail/relational.hpp"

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
    const FkPlan plan(sk, map, false);
    FkPlan::Context context(plan);
    std::array<Vec3, kJointCount> rest;
    plan.run({}, rest, context);
    BodyUnits u = body_units(rest.data());
    // A rest pose that folds the clavicles (the Ubisoft LAFAN1 rig's, for one) puts the
    // shoulders close together, and every threshold in shoulder widths with them ("arm
    // sideways" on for most of a walk). The width then is what the bones give
    // whatever their rest angles: the clavicles' roots' distance across the body (the hips'
    // direction) plus each clavicle-to-shoulder bone laid sideways. A rest pose that is a
    // T-pose (or close to one) keeps its own width, so that rigs with ordinary rests read
    // as they always did (docs/design.md, "Rigs").
    const Vec3 across = rest[lhip] - rest[rhip];
    const float across_length = norm(across);
    if (across_length > 0) {
        const float unfolded = dot(rest[lclavicle] - rest[rclavicle], across) / across_length +
                               distance(rest[lclavicle], rest[lshoulder]) + distance(rest[rclavicle], rest[rshoulder]);
        if (u.shoulder_width < kFoldedRestRatio * unfolded) u.shoulder_width = unfolded;
    }
    return u;
}

int velocity_window(double fps) {
    return std::max(1, static_cast<int>(std::ceil(fps / 10.0 - 1e-9)));
}

void FeatureTracker::reset(const BodyUnits& units, double fps) {
    u_ = units;
    fps_ = static_cast<float>(fps);
    window_ = std::min(velocity_window(fps), kMaxVelocityWindow);
    seen_ = 0;
    head_ = 0;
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
    static_assert(std::size(feature_tests::kVelocityJoints) == kVelocityJoints);
    // Velocities over the trailing window.
    const int ring = window_ + kBlock;
    const int slot = head_;
    for (int i = 0; i < kVelocityJoints; ++i) history_[slot][i] = p[feature_tests::kVelocityJoints[i]];
    const int k = std::min(seen_, window_);
    const int old = slot - k < 0 ? slot - k + ring : slot - k;
    head_ = slot + 1 == ring ? 0 : slot + 1;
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

// Four frames at once, one per lane, in the same operations as step() (feature_tests.hpp),
// so the codes are bit for bit those of four steps; the hysteresis then runs frame by
// frame. The ring holds window + 4 frames, so the block's own frames, written first, do
// not overwrite the oldest frame a lane still needs.
void FeatureTracker::step_block(const Vec3* const* frames, int count, FrameCodes* out) {
    using F = FloatLanes;
    constexpr int W = kBlock;
    constexpr int kFloats = static_cast<int>(kJointCount) * 3;
    static_assert(sizeof(F) == W * sizeof(float) && kFloats % W == 0);
    const int ring = window_ + kBlock;
    // The block's joints, transposed so that lane l holds frame l (the last frame repeated
    // past count).
    const float* rows[W];
    for (int l = 0; l < W; ++l) rows[l] = reinterpret_cast<const float*>(frames[std::min(l, count - 1)]);
    alignas(16) float lanes[kFloats][W];
#if defined(__SSE__)
    for (int c = 0; c < kFloats; c += W) {
        __m128 r0 = _mm_loadu_ps(rows[0] + c), r1 = _mm_loadu_ps(rows[1] + c), r2 = _mm_loadu_ps(rows[2] + c),
               r3 = _mm_loadu_ps(rows[3] + c);
        _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
        _mm_store_ps(lanes[c], r0), _mm_store_ps(lanes[c + 1], r1), _mm_store_ps(lanes[c + 2], r2),
            _mm_store_ps(lanes[c + 3], r3);
    }
#else
    for (int c = 0; c < kFloats; ++c)
        for (int l = 0; l < W; ++l) lanes[c][l] = rows[l][c];
#endif
    V3<F> joints[kJointCount];
    for (std::size_t j = 0; j < kJointCount; ++j)
        joints[j] = {*reinterpret_cast<const F*>(lanes[3 * j]), *reinterpret_cast<const F*>(lanes[3 * j + 1]),
                     *reinterpret_cast<const F*>(lanes[3 * j + 2])};
    // Velocities: frame f against frame f - k, k = min(f, window), from the ring.
    int slot[W];  // frame l's place in the ring
    for (int l = 0; l < W; ++l) {
        const int at = head_ + std::min(l, count - 1);
        slot[l] = at >= ring ? at - ring : at;
    }
    for (int l = 0; l < count; ++l)
        for (int i = 0; i < kVelocityJoints; ++i) history_[slot[l]][i] = frames[l][feature_tests::kVelocityJoints[i]];
    F factor{};
    int old[W];
    for (int l = 0; l < W; ++l) {
        const int k = std::min(seen_ + std::min(l, count - 1), window_);
        factor[l] = k > 0 ? fps_ / static_cast<float>(k) : 0.0f;
        old[l] = slot[l] - k < 0 ? slot[l] - k + ring : slot[l] - k;
    }
    head_ = slot[count - 1] + 1 == ring ? 0 : slot[count - 1] + 1;
    F speed[kVelocityJoints];
    for (int i = 0; i < kVelocityJoints; ++i) {
        const Vec3 &o0 = history_[old[0]][i], &o1 = history_[old[1]][i], &o2 = history_[old[2]][i],
                   &o3 = history_[old[3]][i];
        const V3<F> then = {F{o0.x, o1.x, o2.x, o3.x}, F{o0.y, o1.y, o2.y, o3.y}, F{o0.z, o1.z, o2.z, o3.z}};
        speed[i] = feature_tests::speed2<F>(joints[feature_tests::kVelocityJoints[i]], then, factor);
    }
    seen_ += count;
    const auto t = feature_tests::relational_tests<F>(joints, speed, u_);
    for (int l = 0; l < count; ++l)
        out[l] = codes_of(state_, t.strict[0][l], t.lenient[0][l], t.strict[1][l], t.lenient[1][l], t.mixed[l]);
}

}  // namespace kinedex
