#include "kinedex/core/runtime/pattern.hpp"

#include <algorithm>
#include <cmath>

#include "kinedex/core/runtime/direction_features.hpp"
#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex {

static_assert(kTemplateFeatureCount + kDirectionFeatureCount == kMaxPatternFeatures);
static_assert(kDirectionTwelve == kDirectionTwelveMask && kGestureFeatureCount <= kMaxPatternFeatures);
static_assert(kGestureTwenty == (PatternCode{1} << kGestureFeatureCount) - 1);
static_assert(kGaitFirstTrackerBit == kGestureFeatureCount && kGaitThree == (PatternCode{1} << kGaitFeatureCount) - 1);
static_assert(kGaitSetCount == kGaitFirstBit + kGaitFeatureCount &&
              kGaitTravel == (PatternCode{1} << kGaitFirstBit) - 1);
static_assert(kCadenceTrackerBit == kGaitFirstTrackerBit + kGaitFeatureCount && kCadenceBit == kGaitSetCount &&
              kGait12SetCount == kGaitSetCount + kCadenceFeatureCount && kCadenceTrackerBit == kQuickStepBit);
static_assert(kSwingTrackerBit == kForearmSwingBit && kSwingBit == kGestureFeatureCount &&
              kGestures22SetCount == kGestureFeatureCount + kSwingFeatureCount &&
              kSwingTwo == (PatternCode{1} << kSwingFeatureCount) - 1);

int feature_count(PatternFeatures set) {
    switch (set) {
        case PatternFeatures::templates39:
            return kTemplateFeatureCount;
        case PatternFeatures::directional51:
            return kTemplateFeatureCount + kDirectionFeatureCount;
        case PatternFeatures::gestures20:
            return kGestureFeatureCount;
        case PatternFeatures::gait11:
            return kGaitSetCount;
        case PatternFeatures::gait12:
            return kGait12SetCount;
        case PatternFeatures::gestures22:
            return kGestures22SetCount;
        case PatternFeatures::relational31:
            break;
    }
    return 31;
}

PatternCode region_mask(PatternFeatures set, FeatureSet region) {
    const auto r = static_cast<int>(region);
    if (set == PatternFeatures::gestures20) {
        // Travel (bits 4-7) lower, turning (0-3) mixed, the hands (8-19) upper.
        constexpr PatternCode kRegion[kSetCount] = {0xF0, 0xFFF00, 0x0F};
        return kRegion[r];
    }
    if (set == PatternFeatures::gestures22) {
        // As gestures20's, the forearm swings (bits 20-21) upper.
        constexpr PatternCode kRegion[kSetCount] = {0xF0, 0x3FFF00, 0x0F};
        return kRegion[r];
    }
    if (set == PatternFeatures::gait11) {
        // Travel (bits 4-7) and gait (8-10) lower, turning (0-3) mixed, upper all of them.
        constexpr PatternCode kRegion[kSetCount] = {0x7F0, 0x7FF, 0x0F};
        return kRegion[r];
    }
    if (set == PatternFeatures::gait12) {
        // As gait11's, quick steps (bit 11) lower.
        constexpr PatternCode kRegion[kSetCount] = {0xFF0, 0xFFF, 0x0F};
        return kRegion[r];
    }
    int first = 0, count = kSetSize[r];
    if (set != PatternFeatures::relational31) {
        constexpr int kFirst[kSetCount] = {14, 0, 26}, kCount[kSetCount] = {12, 14, 13};
        first = kFirst[r], count = kCount[r];
    } else {
        for (int k = 0; k < r; ++k) first += kSetSize[k];
    }
    PatternCode mask = ((PatternCode{1} << count) - 1) << first;
    if (set == PatternFeatures::directional51) {
        // Direction features 0-7 (turning, turned, travel) are mixed, 8-11 (the hands) upper.
        constexpr PatternCode kBody = PatternCode{0xFF} << kTemplateFeatureCount;
        constexpr PatternCode kHands = PatternCode{0xF00} << kTemplateFeatureCount;
        if (region == FeatureSet::mixed) mask |= kBody;
        if (region == FeatureSet::upper) mask |= kHands;
    }
    return mask;
}

std::string_view feature_set_name(PatternFeatures set) {
    switch (set) {
        case PatternFeatures::templates39:
            return "templates39";
        case PatternFeatures::directional51:
            return "directional51";
        case PatternFeatures::gestures20:
            return "gestures20";
        case PatternFeatures::gait11:
            return "gait11";
        case PatternFeatures::gait12:
            return "gait12";
        case PatternFeatures::gestures22:
            return "gestures22";
        case PatternFeatures::relational31:
            break;
    }
    return "relational31";
}

std::optional<PatternFeatures> parse_pattern_features(std::string_view name) {
    for (int s = 0; s < kPatternFeatureSets; ++s)
        if (name == feature_set_name(static_cast<PatternFeatures>(s))) return static_cast<PatternFeatures>(s);
    return std::nullopt;
}

std::string_view pattern_feature_name(PatternFeatures set, int f) {
    if (set == PatternFeatures::directional51 && f >= kTemplateFeatureCount)
        return kDirectionFeatureNames[f - kTemplateFeatureCount];
    if (set == PatternFeatures::gestures20) return kDirectionFeatureNames[f];
    if (set == PatternFeatures::gestures22)
        return kDirectionFeatureNames[f < kSwingBit ? f : f - kSwingBit + kSwingTrackerBit];
    if (set == PatternFeatures::gait11 || set == PatternFeatures::gait12)
        return kDirectionFeatureNames[f < kGaitFirstBit ? f : f - kGaitFirstBit + kGaitFirstTrackerBit];
    if (set != PatternFeatures::relational31) return kTemplateFeatureNames[f];
    for (int s = 0; s < kSetCount; ++s) {
        if (f < kSetSize[s]) return feature_name(static_cast<FeatureSet>(s), f);
        f -= kSetSize[s];
    }
    return {};
}

std::uint32_t combined_code(const FrameCodes& c) {
    return static_cast<std::uint32_t>(c[0]) | static_cast<std::uint32_t>(c[1]) << 11 |
           static_cast<std::uint32_t>(c[2]) << 23;
}

int decimation_for(double fps) {
    return std::max(1, static_cast<int>(std::lround(fps / kTemplateRate)));
}

void quantize(MotionTemplate& t, float delta) {
    t.gray_delta = delta;
    t.quantized.clear();
    for (const auto& c : t.mt) {
        std::array<std::uint8_t, kMaxPatternFeatures> q{};  // past the set's count: required 0
        for (int f = 0; f < feature_count(t.features); ++f) q[f] = c[f] <= delta ? 0 : c[f] >= 1 - delta ? 1 : 2;
        t.quantized.push_back(q);
    }
}

}  // namespace kinedex
