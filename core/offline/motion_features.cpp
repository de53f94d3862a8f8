#include "kinedex/core/offline/motion_features.hpp"

#include <array>
#include <span>
#include <string_view>

namespace kinedex {
namespace {

// The features of `set` whose name contains (`exact`: is) one of `words`.
PatternCode named(PatternFeatures set, std::span<const std::string_view> words, bool exact) {
    PatternCode out = 0;
    for (int f = 0; f < feature_count(set); ++f) {
        const std::string_view name = pattern_feature_name(set, f);
        for (const std::string_view word : words)
            if (exact ? name == word : name.find(word) != std::string_view::npos) out |= PatternCode{1} << f;
    }
    return out;
}

}  // namespace

PatternCode motion_features(PatternFeatures set) {
    static constexpr std::array<std::string_view, 11> kMotionWords = {
        "_fast",   "moving", "approaching", "rising",      "lowering",       "waving",
        "turning", "turned", "flight",      "quick_steps", "no_foot_planted"};
    return named(set, kMotionWords, false);
}

PatternCode travel_features(PatternFeatures set) {
    static constexpr std::array<std::string_view, 4> kTravelNames = {"moving_forward", "moving_backward", "moving_left",
                                                                     "moving_right"};
    return named(set, kTravelNames, true);
}

PatternCode gait_features(PatternFeatures set) {
    static constexpr std::array<std::string_view, 4> kGaitNames = {"travelling_fast", "no_foot_planted", "flight",
                                                                   "quick_steps"};
    return named(set, kGaitNames, true);
}

}  // namespace kinedex
