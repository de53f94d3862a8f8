// Gesture patterns learned from examples: motion templates (spec §8.1) over the 31
// features or the 39 of spec §6, ranked by the MT distance (spec §8.2) with a learned threshold (null rejection);
// a pattern file may hold a segment pattern instead (core/segment_pattern.hpp).
// Every decision is causal: the distance at a frame uses only frames up to it, so a live
// matcher running the same streaming DTW fires on the same frames.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/feature_names.hpp"
#include "core/features.hpp"
#include "core/segment_pattern.hpp"

namespace kinedex {

inline constexpr double kTemplateRate = 30.0;  // template columns per second (spec §2.5)

// The feature set a pattern is written in: the 31 relational features of the 2005 paper
// (the three index sets side by side), or the 39 of the motion-templates paper (spec §6).
enum class PatternFeatures : std::uint8_t { relational31 = 0, templates39 = 1 };
inline constexpr int kMaxPatternFeatures = 39;
// One frame's features in a pattern's set, feature f as bit f.
using PatternCode = std::uint64_t;
int feature_count(PatternFeatures set);
std::string_view feature_set_name(PatternFeatures set);  // "relational31", "templates39"
std::optional<PatternFeatures> parse_pattern_features(std::string_view name);
std::string_view pattern_feature_name(PatternFeatures set, int f);

// The 31 features of a frame as one mask: lower bits 0-10, upper 11-22, mixed 23-30.
std::uint32_t combined_code(const FrameCodes& c);
// Left/right mirror of a code (the sets' symmetric feature pairs swapped).
PatternCode mirror_code(PatternFeatures set, PatternCode code);

// One frame's codes in both sets, as the per-frame path hands them to patterns.
struct PatternFrame {
    PatternCode relational31 = 0, templates39 = 0;
    PatternCode code(PatternFeatures set) const {
        return set == PatternFeatures::templates39 ? templates39 : relational31;
    }
};

// Every k-th frame's code, k = max(1, round(fps / 30)), starting at frame 0.
int decimation_for(double fps);
std::vector<PatternCode> decimate(std::span<const PatternCode> frames, int k);
std::vector<PatternCode> decimate(std::span<const FrameCodes> frames, int k);  // in the 31-feature set
// Per-frame codes of the 31-feature set.
std::vector<PatternCode> relational_codes(std::span<const FrameCodes> frames);
// Every frame's code in a feature set, computed from joint positions.
std::vector<PatternCode> pattern_codes(PatternFeatures set, const Poses& poses, const BodyUnits& units);

// A pattern file holds a motion template (spec §8) or a segment pattern (spec §7, see
// core/segment_pattern.hpp).
enum class PatternKind : std::uint8_t { motion_template = 0, segments = 1 };

struct Pattern {
    std::string name;
    PatternKind kind = PatternKind::motion_template;
    SegmentPattern segments;  // kind segments: the pattern; the fields below are unused
    PatternFeatures features = PatternFeatures::relational31;
    // The motion template: per column the fraction of examples with each feature on
    // (features beyond the set's count are 0).
    std::vector<std::array<float, kMaxPatternFeatures>> mt;
    // Entries within gray_delta of 0 or 1 are required, the rest are "gray" (don't care).
    float gray_delta = 0.1f;
    // Quantized: 0, 1, or 2 for gray, per column and feature.
    std::vector<std::array<std::uint8_t, kMaxPatternFeatures>> quantized;
    float threshold = 0.1f;                   // accept a match when its MT distance is at most this
    double min_seconds = 0, max_seconds = 0;  // example durations
    std::vector<float> example_distances;     // leave-one-out distances of the examples
    std::vector<std::string> examples;
    bool mirrored = false;
    int columns() const { return static_cast<int>(mt.size()); }
};

struct LearnOptions {
    int iterations = 3;
    // Stricter than the spec's 0.1: an entry is required only when all the examples (or
    // all but one in twenty) agree. With the dozen examples of two performers that HDM05
    // gives per class, 0.1 keeps entries where one example in ten disagrees, and unseen
    // performers then mismatch exactly there (leave-one-actor-out mean F1 0.896 at 0.1,
    // 0.932 at 0.05).
    float gray_delta = 0.05f;
    PatternFeatures features = PatternFeatures::relational31;
};

// Learns from example feature sequences (decimated combined codes); `negatives` (other
// actions) let the threshold be chosen for null rejection; without them the threshold is
// set from the examples' leave-one-out distances alone.
// Examples and negatives are decimated codes in options.features.
Pattern learn_pattern(const std::string& name, const std::vector<std::vector<PatternCode>>& examples,
                      const std::vector<std::vector<PatternCode>>& negatives, const LearnOptions& options = {});

// The F1-best threshold between distances of positives (accepted when at most it) and of
// negatives, placed halfway to the next larger distance so that it is not on an edge.
float choose_threshold(std::vector<float> positives, std::vector<float> negatives);

// The pattern with left and right exchanged.
Pattern mirrored(const Pattern& p);

// Streaming subsequence DTW of a template against a sequence of columns (spec §8.2:
// steps (1,1), (1,2), (2,1) with weights 1, 1, 2; free start). Per column O(template)
// work and no allocation after construction. The local cost counts mismatches over the
// template's non-gray entries divided by their total number (rather than per column as in
// §8.2): a column with one stable feature then weighs one entry, not a whole column, which
// measured better on HDM05 (mean F1 0.896 against 0.893).
class MtMatcher {
public:
    // prune_above: cells whose distance exceeds it are dropped. Costs are non-negative, so
    // no path through such a cell can end within it: every answer at or below the limit
    // (distance and start) is exactly as without pruning, and a dormant pattern costs one
    // column test per push instead of a whole template column.
    explicit MtMatcher(const Pattern& p, float prune_above = std::numeric_limits<float>::infinity());
    void reset();
    // Feeds the next column; returns the MT distance of the best match ending here
    // (infinity while none) and sets `start` to the column where that match began.
    float push(PatternCode code, std::int64_t& start);
    std::int64_t columns_seen() const { return j_; }
    // No cell within the limit in the last two columns: the next push can only start a
    // match at row 0, so a caller may skip pushes (columns whose row-0 cost exceeds the
    // limit) and resume at a later column; the answers are as if every column was pushed.
    bool dormant() const { return b1_.lo > b1_.hi && b2_.lo > b2_.hi; }
    void resume_at(std::int64_t column) { j_ = column; }
    // The most mismatches row 0 may have for a cell there to be kept (-1: none).
    int row0_mismatch_limit() const;
    PatternCode row0_care() const { return rows_ == 0 ? 0 : rows_codes_[1]; }
    PatternCode row0_value() const { return rows_ == 0 ? 0 : rows_codes_[0]; }

private:
    struct Band {  // rows with a finite distance: [lo, hi], empty when lo > hi
        int lo, hi;
    };
    static constexpr int kLanes = 4;  // rows per vector
    static constexpr int kPad = 2;    // infinite rows before row 0 (predecessors of rows 0 and 1)
    // Per template column its value and non-gray mask side by side, kLanes rows of zeros
    // past the last. Then three columns of D and three of the match start (a column
    // number's low 32 bits), each `stride_` long with kPad rows before row 0 and kLanes
    // after the last. The columns rotate instead of being swapped: slot slot_ is written,
    // the slot before it holds column j-1, the one before that column j-2 (and, until
    // cleared, j-3). Three arrays rather than eight: with thousands of templates the
    // pushes are memory traffic.
    std::vector<std::uint64_t> rows_codes_;
    std::vector<float> d_;
    std::vector<std::uint32_t> s_;
    int rows_ = 0, stride_ = 0, slot_ = 0;
    float* d(int slot) { return d_.data() + slot * stride_ + kPad; }
    std::uint32_t* s(int slot) { return s_.data() + slot * stride_ + kPad; }
    float unit_ = 0;  // cost of one mismatch
    float limit_;
    Band b1_{}, b2_{}, b0_{};
    std::int64_t j_ = 0;
};

// A pattern's hit, in a motion's frames.
struct PatternHit {
    std::int32_t start = 0, end = 0, fire = 0;
    float score = 0;  // MT distance (smaller is better)
};

// The firing rule of one pattern over a stream of frames, shared by offline search and
// the live matcher so that both decide identically: every k-th frame (k from the rate,
// counted from the first frame) feeds the DTW; a hit fires at the first column whose
// distance is within the threshold, and a further hit must start after the previous fire.
// The rule itself, given the DTW's answer at column `column` (frame `frame`, every k-th).
struct FiringRule {
    float threshold = 0;
    std::int64_t last_fire = -1;  // column of the previous fire
    bool fires(float d, std::int64_t start, std::int64_t column, std::int64_t frame, int k, PatternHit& hit) {
        if (!(d <= threshold) || start <= last_fire) return false;
        last_fire = column;
        hit = {static_cast<std::int32_t>(start * k), static_cast<std::int32_t>(frame + 1),
               static_cast<std::int32_t>(frame), d};
        return true;
    }
};

class PatternTracker {
public:
    PatternTracker(const Pattern& p, double fps)
        : matcher_(p, p.threshold), rule_{p.threshold}, k_(decimation_for(fps)) {}
    // Feeds frame `frame` (0-based, consecutive), its code in the pattern's feature set;
    // true when the pattern fires on it.
    bool push(PatternCode code, std::int64_t frame, PatternHit& hit) {
        if (frame % k_ != 0) return false;
        std::int64_t start;
        const float d = matcher_.push(code, start);
        return rule_.fires(d, start, matcher_.columns_seen() - 1, frame, k_, hit);
    }

private:
    MtMatcher matcher_;
    FiringRule rule_;
    int k_;
};

// Hits in one motion's features, decided causally: a hit fires at the first column whose
// distance is within the threshold; further hits must start after the previous fire.
// `frames`: every frame's code in the pattern's feature set.
std::vector<PatternHit> search_pattern(const Pattern& p, std::span<const PatternCode> frames, double fps);
// The smallest MT distance anywhere in the motion (for thresholds and ranking).
float min_distance(const Pattern& p, const std::vector<PatternCode>& columns);

// Documented, versioned JSON (see docs/patterns.md).
std::string pattern_to_json(const Pattern& p);
Pattern pattern_from_json(const std::string& path, const std::string& text);

}  // namespace kinedex
