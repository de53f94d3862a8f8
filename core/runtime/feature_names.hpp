// The 31 relational features of the 2005 paper: three sets, names and order of the
// command-line contract. Feature k of a set is bit k of that set's code.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace kinedex {

enum class FeatureSet : int { lower = 0, upper = 1, mixed = 2 };
inline constexpr int kSetCount = 3;
inline constexpr std::array<int, kSetCount> kSetSize = {11, 12, 8};
inline constexpr std::array<std::string_view, kSetCount> kSetNames = {"lower", "upper", "mixed"};

inline constexpr std::array<std::string_view, 11> kLowerNames = {
    "rfoot_front", "lfoot_front", "rfoot_raised",  "lfoot_raised",  "rfoot_fast",  "lfoot_fast",
    "rknee_bent",  "lknee_bent",  "rleg_sideways", "lleg_sideways", "legs_crossed"};
inline constexpr std::array<std::string_view, 12> kUpperNames = {
    "rhand_front", "lhand_front", "rhand_raised", "lhand_raised", "rarm_sideways", "larm_sideways",
    "relbow_bent", "lelbow_bent", "rhand_fast",   "lhand_fast",   "arms_crossed",  "hands_touching"};
inline constexpr std::array<std::string_view, 8> kMixedNames = {
    "rhand_touch_leg", "lhand_touch_leg", "rhand_touch_head", "lhand_touch_head",
    "rhand_touch_hip", "lhand_touch_hip", "torso_bent",       "root_fast"};

inline std::string_view feature_name(FeatureSet s, int bit) {
    switch (s) {
        case FeatureSet::lower:
            return kLowerNames[bit];
        case FeatureSet::upper:
            return kUpperNames[bit];
        case FeatureSet::mixed:
            return kMixedNames[bit];
    }
    return {};
}

inline std::optional<FeatureSet> parse_feature_set(std::string_view name) {
    for (int s = 0; s < kSetCount; ++s)
        if (kSetNames[s] == name) return static_cast<FeatureSet>(s);
    return std::nullopt;
}

// A feature by name: its set and bit.
struct FeatureRef {
    FeatureSet set;
    int bit;
};
inline std::optional<FeatureRef> find_feature(std::string_view name) {
    for (int s = 0; s < kSetCount; ++s)
        for (int b = 0; b < kSetSize[s]; ++b)
            if (feature_name(static_cast<FeatureSet>(s), b) == name) return FeatureRef{static_cast<FeatureSet>(s), b};
    return std::nullopt;
}

using FeatureCode = std::uint16_t;
// A frame's 39 features of the motion-templates paper (core/template_features.hpp), F_k as bit k-1.
inline constexpr int kTemplateFeatureCount = 39;
using TemplateCode = std::uint64_t;
// The three set codes of one frame.
using FrameCodes = std::array<FeatureCode, kSetCount>;

// All features of a set as a mask.
inline FeatureCode full_mask(FeatureSet set) {
    return static_cast<FeatureCode>((1u << kSetSize[static_cast<int>(set)]) - 1);
}

}  // namespace kinedex
