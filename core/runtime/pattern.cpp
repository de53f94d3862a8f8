#include "kinedex/core/runtime/pattern.hpp"

#include <algorithm>
#include <cmath>

#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex {

int feature_count(PatternFeatures set) {
    return set == PatternFeatures::templates39 ? kTemplateFeatureCount : 31;
}

PatternCode region_mask(PatternFeatures set, FeatureSet region) {
    const auto r = static_cast<int>(region);
    int first = 0, count = kSetSize[r];
    if (set == PatternFeatures::templates39) {
        constexpr int kFirst[kSetCount] = {14, 0, 26}, kCount[kSetCount] = {12, 14, 13};
        first = kFirst[r], count = kCount[r];
    } else {
        for (int k = 0; k < r; ++k) first += kSetSize[k];
    }
    return ((PatternCode{1} << count) - 1) << first;
}

std::string_view feature_set_name(PatternFeatures set) {
    return set == PatternFeatures::templates39 ? "templates39" : "relational31";
}

std::optional<PatternFeatures> parse_pattern_features(std::string_view name) {
    if (name == "relational31") return PatternFeatures::relational31;
    if (name == "templates39") return PatternFeatures::templates39;
    return std::nullopt;
}

std::string_view pattern_feature_name(PatternFeatures set, int f) {
    if (set == PatternFeatures::templates39) return kTemplateFeatureNames[f];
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
