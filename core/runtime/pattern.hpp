// A gesture pattern as the matchers take it: a name and one of two kinds, a motion
// template (spec §8.1, matched by the MT-distance DTW of core/runtime/mt_matcher.hpp) or a
// segment pattern (spec §7, core/runtime/segment_pattern.hpp). Plain data; learning, files
// and offline search are core/offline's (pattern_learning, pattern_json, pattern_search).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "kinedex/core/runtime/feature_names.hpp"
#include "kinedex/core/runtime/segment_pattern.hpp"

namespace kinedex {

inline constexpr double kTemplateRate = 30.0;  // template columns per second (spec §2.5)

// The feature set a template is written in: the 31 relational features of the 2005 paper
// (the three index sets side by side), the 39 of the motion-templates paper (spec §6), or
// those 39 followed by the twelve direction features (core/runtime/direction_features.hpp):
// turning, turned and travel direction, a hand above the head, waving (docs/design.md); or
// gestures20, those twelve and eight hand levels and motions without the 39's postures (the
// same tracker, docs/design.md, "The gestures20 set"); or gait11, the tracker's turning,
// turned and travel features and three gait features (travelling fast for the body's size,
// no foot planted, flight), without any of the hands' or the postures (docs/design.md, "The
// gait11 set"); or gait12, gait11 and quick steps (the last step shorter than a walk's,
// docs/design.md, "The gait12 set"); or gestures22, gestures20 and each forearm swinging
// back and forth across the body (docs/design.md, "The gestures22 set").
enum class PatternFeatures : std::uint8_t {
    relational31 = 0,
    templates39 = 1,
    directional51 = 2,
    gestures20 = 3,
    gait11 = 4,
    gait12 = 5,
    gestures22 = 6
};
inline constexpr int kPatternFeatureSets = 7;
inline constexpr int kMaxPatternFeatures = 51;
// One frame's features in a pattern's set, feature f as bit f.
using PatternCode = std::uint64_t;
// The twelve direction features of the 51 among the direction tracker's features; the
// twenty of gestures20; gait11's: the turning, turned and travel features (bits 0-7) and
// the three gait features (the tracker's bits 20-22, gait11's 8-10).
inline constexpr PatternCode kDirectionTwelve = 0xFFF;
inline constexpr PatternCode kGestureTwenty = 0xFFFFF;
inline constexpr PatternCode kGaitTravel = 0xFF;
inline constexpr int kGaitFirstTrackerBit = 20, kGaitFirstBit = 8;
inline constexpr PatternCode kGaitThree = 0x7;
inline constexpr int kGaitSetCount = 11;
// gait12's: gait11's, then quick steps (the tracker's bit 23) as bit 11.
inline constexpr int kCadenceTrackerBit = 23, kCadenceBit = 11;
inline constexpr int kGait12SetCount = 12;
// gestures22's: gestures20's, then the forearm swings (the tracker's bits 24-25) as bits 20-21.
inline constexpr int kSwingTrackerBit = 24, kSwingBit = 20;
inline constexpr PatternCode kSwingTwo = 0x3;
inline constexpr int kGestures22SetCount = 22;
int feature_count(PatternFeatures set);
// "relational31", "templates39", "directional51", "gestures20", "gait11", "gait12",
// "gestures22"
std::string_view feature_set_name(PatternFeatures set);
std::optional<PatternFeatures> parse_pattern_features(std::string_view name);
std::string_view pattern_feature_name(PatternFeatures set, int f);

// The features of a body region in a pattern feature set, as a mask: the 31 are lower,
// upper, mixed one after another; the 39 are upper (F1-F14), lower (F15-F26), mixed
// (F27-F39) (spec §6); in the 51, the hands' direction features are upper, turning and
// travel mixed; in the 20, the hands' are upper, travel lower, turning mixed; in gait11,
// travel and gait lower, turning mixed, and upper every feature (it has none of the upper
// body's: so a region chosen never leaves a template without features); gait12 as gait11,
// quick steps lower; gestures22 as gestures20, the forearm swings upper.
PatternCode region_mask(PatternFeatures set, FeatureSet region);

// The 31 features of a frame as one mask: lower bits 0-10, upper 11-22, mixed 23-30.
std::uint32_t combined_code(const FrameCodes& c);

// One frame's codes in every set, as the per-frame path hands them to patterns: the 31,
// the 39, and the direction tracker's features (its first twelve are bits 39-50 of the 51's
// code; its first twenty are the gestures20 code; gait11's are its bits 0-7 and 20-22;
// gait12's those and its bit 23; gestures22's its first twenty and bits 24-25).
struct PatternFrame {
    PatternCode relational31 = 0, templates39 = 0, directions = 0;
    PatternCode code(PatternFeatures set) const {
        switch (set) {
            case PatternFeatures::templates39:
                return templates39;
            case PatternFeatures::directional51:
                return templates39 | (directions & kDirectionTwelve) << kTemplateFeatureCount;
            case PatternFeatures::gestures20:
                return directions & kGestureTwenty;
            case PatternFeatures::gait11:
                return gait11();
            case PatternFeatures::gait12:
                return gait11() | (directions >> kCadenceTrackerBit & 1) << kCadenceBit;
            case PatternFeatures::gestures22:
                return (directions & kGestureTwenty) | (directions >> kSwingTrackerBit & kSwingTwo) << kSwingBit;
            case PatternFeatures::relational31:
                break;
        }
        return relational31;
    }
    PatternCode gait11() const {
        return (directions & kGaitTravel) | (directions >> kGaitFirstTrackerBit & kGaitThree) << kGaitFirstBit;
    }
};

// Every k-th frame feeds a template, k = max(1, round(fps / 30)), starting at frame 0.
int decimation_for(double fps);

// The most a motion template's matcher warps time by: a match may run up to this many times
// faster or slower than the template (spec §8.2's steps: 2).
inline constexpr int kSpecTemplateWarp = 2;
inline constexpr int kMaxTemplateWarp = 4;

// A motion template (spec §8.1): per column the fraction of examples with each feature on,
// and the threshold on the MT distance below which a match fires (null rejection).
struct MotionTemplate {
    PatternFeatures features = PatternFeatures::relational31;
    // Features beyond the set's count are 0.
    std::vector<std::array<float, kMaxPatternFeatures>> mt;
    // Entries within gray_delta of 0 or 1 are required, the rest are "gray" (don't care).
    float gray_delta = 0.1f;
    // Quantized: 0, 1, or 2 for gray, per column and feature (from mt and gray_delta).
    std::vector<std::array<std::uint8_t, kMaxPatternFeatures>> quantized;
    float threshold = 0.1f;                   // accept a match when its MT distance is at most this
    double min_seconds = 0, max_seconds = 0;  // example durations
    std::vector<float> example_distances;     // leave-one-out distances of the examples
    // The most the matcher warps time by (kSpecTemplateWarp to kMaxTemplateWarp): steps
    // (1,k) and (k,1) for k up to it (core/runtime/mt_matcher.hpp).
    int max_warp = kSpecTemplateWarp;
    int columns() const { return static_cast<int>(mt.size()); }
};

// Sets `quantized` from `mt` and `delta` (and gray_delta to delta).
void quantize(MotionTemplate& t, float delta);

struct Pattern {
    std::string name;
    std::variant<MotionTemplate, SegmentPattern> body;  // its kind
    std::vector<std::string> examples;                  // where it was learned from
    bool mirrored = false;

    // The template, or nullptr for a segment pattern (and the other way round).
    const MotionTemplate* motion_template() const { return std::get_if<MotionTemplate>(&body); }
    MotionTemplate* motion_template() { return std::get_if<MotionTemplate>(&body); }
    const SegmentPattern* segment_pattern() const { return std::get_if<SegmentPattern>(&body); }
    SegmentPattern* segment_pattern() { return std::get_if<SegmentPattern>(&body); }
};

}  // namespace kinedex
