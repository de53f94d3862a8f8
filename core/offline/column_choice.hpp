// The columns a template specifies: of a set's features, the few that tell its examples
// from the negatives, the rest gray (docs/patterns.md, "How learn chooses"; docs/design.md,
// "Columns chosen by what they separate"). Every specified feature is a chance for a
// performer never seen to differ (bent arms, pumping arms, a shuffle), and a template that
// checks only what separates it from what it must reject keeps its nearest negatives
// farther, so that its threshold is looser.
//
// The evidence is one alignment per clip on every feature: the best match's cells, and per
// feature how many of the specified entries it crosses disagree (weighted as the matcher
// weighs its steps). A subset's distance is then approximated on the same path, as the
// subset's mismatches over the subset's entries; the subset chosen on it is verified by a
// real learn (pattern_choice.cpp).
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

using FeatureTally = std::array<float, kMaxPatternFeatures>;

// A gray ("don't care") entry of MotionTemplate::quantized, as quantize() writes it.
inline constexpr std::uint8_t kGrayQuantized = 2;

// A clip's best match to a template, per feature: the weighted mismatches along it, and
// the template's specified entries per feature (the distance's denominator).
struct FeatureMismatches {
    FeatureTally mismatches{};
    FeatureTally entries{};
    float distance = 0;  // the match's MT distance, as min_distance gives it (infinity: none)
};

// The best match of `columns` to `t` (the matcher's steps, free start and end) and its
// per-feature mismatches. A clip with no match within the warp has distance infinity and
// no mismatches.
FeatureMismatches mismatches_along_match(const MotionTemplate& t, std::span<const PatternCode> columns);

// A subset's approximate MT distance on the match found on every feature: its mismatches
// over its entries (0 when it has none).
float subset_distance(const FeatureMismatches& m, PatternCode subset);

// The evidence for one set's template: each example against the template learned without
// its performer, each negative (and mirror image, when they are negatives) against the
// template from every example.
struct ColumnEvidence {
    PatternFeatures features = PatternFeatures::relational31;
    std::vector<FeatureMismatches> examples, negatives;
};

// The subset chosen by a greedy backward pass: starting with every feature the template
// from every example specifies somewhere, the feature whose removal gives the fewest clips
// wrong at the F1-best cut (choose_threshold) between the examples' and the negatives'
// approximate distances, then the most tolerance (column_choice.cpp: the entries a
// performer never seen may break beyond those it is expected to), is dropped while that
// improves. 0 when nothing is specified.
PatternCode choose_columns(const ColumnEvidence& evidence);

// The columns averaged from examples as a template specifying only `subset` (the other
// entries gray), quantized and trimmed as finished_template does.
MotionTemplate subset_template(std::vector<TemplateColumn> columns, PatternFeatures features, PatternCode subset,
                               float gray_delta, int max_warp);

}  // namespace kinedex
