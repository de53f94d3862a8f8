#include "kinedex/core/offline/mirror.hpp"

#include <algorithm>
#include <cassert>

#include "kinedex/core/runtime/direction_features.hpp"
#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex {

namespace {

// Symmetric pairs of the combined 31-feature code (left/right exchanged by a mirror).
constexpr int kMirrorPairs[][2] = {{0, 1},   {2, 3},   {4, 5},   {6, 7},   {8, 9},   {11, 12}, {13, 14},
                                   {15, 16}, {17, 18}, {19, 20}, {23, 24}, {25, 26}, {27, 28}};

// The feature each feature of a set becomes in the mirror image.
std::array<int, kMaxPatternFeatures> mirror_permutation(PatternFeatures set) {
    std::array<int, kMaxPatternFeatures> to{};
    for (int f = 0; f < kMaxPatternFeatures; ++f) to[f] = f;
    if (set == PatternFeatures::gestures20) {
        for (int d = 0; d < kGestureFeatureCount; ++d) to[d] = kDirectionMirror[d];
    } else if (set == PatternFeatures::gestures22) {
        for (int d = 0; d < kGestureFeatureCount; ++d) to[d] = kDirectionMirror[d];
        for (int d = 0; d < kSwingFeatureCount; ++d)
            to[kSwingBit + d] = kSwingBit + kDirectionMirror[kSwingTrackerBit + d] - kSwingTrackerBit;
    } else if (set == PatternFeatures::gait11 || set == PatternFeatures::gait12) {
        // Turning, turned and travel as the tracker's; the gait features are their own images.
        for (int d = 0; d < kGaitFirstBit; ++d) to[d] = kDirectionMirror[d];
    } else if (set != PatternFeatures::relational31) {
        for (int f = 0; f < kTemplateFeatureCount; ++f) to[f] = kTemplateMirror[f] - 1;
        if (set == PatternFeatures::directional51)
            for (int d = 0; d < kDirectionFeatureCount; ++d)
                to[kTemplateFeatureCount + d] = kTemplateFeatureCount + kDirectionMirror[d];
    } else {
        for (const auto& p : kMirrorPairs) to[p[0]] = p[1], to[p[1]] = p[0];
    }
    return to;
}
// Where a set's bits sit in the combined 31-feature code (lower, upper, mixed).
int set_offset(FeatureSet set) {
    int offset = 0;
    for (int s = 0; s < static_cast<int>(set); ++s) offset += kSetSize[s];
    return offset;
}

FeatureCode mirror_in_set(FeatureSet set, FeatureCode code) {
    const int offset = set_offset(set);
    const PatternCode m = mirror_code(PatternFeatures::relational31, PatternCode{code} << offset) >> offset;
    // The mirror pairs of the 31 lie within one set (left and right foot, hand, ...): a
    // property of the feature table, not of any input.
    assert(!(m & ~PatternCode{full_mask(set)}) && "mirror leaves the feature set");
    return static_cast<FeatureCode>(m);
}

}  // namespace

PatternCode mirror_code(PatternFeatures set, PatternCode code) {
    const auto to = mirror_permutation(set);
    PatternCode out = 0;
    for (int f = 0; f < feature_count(set); ++f) out |= ((code >> f) & 1) << to[f];
    return out;
}

SegmentPattern mirrored(const SegmentPattern& p) {
    SegmentPattern m = p;
    m.mask = mirror_in_set(p.set, p.mask);
    for (FeatureCode& v : m.values) v = mirror_in_set(p.set, v);
    for (auto& a : m.alternatives) {
        for (FeatureCode& v : a) v = mirror_in_set(p.set, v);
        std::sort(a.begin(), a.end());
    }
    return m;
}

Pattern mirrored(const Pattern& p) {
    Pattern m = p;
    m.mirrored = !p.mirrored;
    if (const SegmentPattern* sp = p.segment_pattern()) {
        m.body = mirrored(*sp);
        return m;
    }
    const MotionTemplate& t = *p.motion_template();
    MotionTemplate& mt = *m.motion_template();
    const auto to = mirror_permutation(t.features);
    for (std::size_t i = 0; i < t.mt.size(); ++i)
        for (int f = 0; f < kMaxPatternFeatures; ++f) {
            mt.mt[i][to[f]] = t.mt[i][f];
            mt.quantized[i][to[f]] = t.quantized[i][f];
        }
    return m;
}

}  // namespace kinedex
