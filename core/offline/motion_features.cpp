#include "kinedex/core/offline/motion_features.hpp"

#include <array>
#include <string_view>

namespace kinedex {

PatternCode motion_features(PatternFeatures set) {
    static constexpr std::array<std::string_view, 11> kMotionWords = {
        "_fast",   "moving", "approaching", "rising",      "lowering",       "waving",
        "turning", "turned", "flight",      "quick_steps", "no_foot_planted"};
    PatternCode out = 0;
    for (int f = 0; f < feature_count(set); ++f) {
        const std::string_view name = pattern_feature_name(set, f);
        for (const std::string_view word : kMotionWords)
            if (name.find(word) != std::string_view::npos) out |= PatternCode{1} << f;
    }
    return out;
}

}  // namespace kinedex
