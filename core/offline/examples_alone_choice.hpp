// Examples alone, several performers: which feature set a template is learned in and its
// threshold, from the examples themselves (docs/patterns.md, "Several performers, examples
// alone"). No negatives are given, so the only clips known not to be the motion are made
// from the examples: each example held still (a gesture's pattern must not fire on its own
// start, middle or end pose held), and, when the motion is not its own mirror image, the
// examples' mirror images.
#pragma once
#include <span>
#include <string>
#include <vector>

#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

// One candidate set's distances, each over the examples in the same order.
struct ExamplesAloneCandidate {
    PatternFeatures set = PatternFeatures::templates39;
    std::vector<float> left_out;  // each example against the template learned without its performer
    std::vector<float> mirror;    // each example's mirror image against the template from every example
    std::vector<float> still;     // each example held still, the nearest of its poses held (held_still_poses)
    // Each example at rest, the nearest of its poses held with every feature of motion off
    // (at_rest_poses); empty: not measured.
    std::vector<float> at_rest;
    std::size_t specified = 0;  // the entries the template from every example specifies (not gray)
    // Each example walked (walked_sequence) against the template from every example; empty:
    // not measured, or the set has no gait feature.
    std::vector<float> walked;
    // The share of the template's columns that require the body to travel (travelling_share).
    float travelling = 0;
};

// The poses an example is held still in: its first, middle and last column, each repeated
// for the example's length. Empty for an empty example.
std::vector<std::vector<PatternCode>> held_still_poses(std::span<const PatternCode> example);

// The poses an example is at rest in: held_still_poses with every feature of motion off
// (motion_features.hpp). In a set of motions alone (a gait's), a steady motion's column held
// still is the motion itself; at rest it is a body standing.
std::vector<std::vector<PatternCode>> at_rest_poses(std::span<const PatternCode> example, PatternFeatures set);

// An example walked: its columns with every gait feature off (motion_features.hpp,
// gait_features): the same path and turns, covered with a foot down and a walk's steps.
// Empty in a set without gait features.
std::vector<PatternCode> walked_sequence(std::span<const PatternCode> example, PatternFeatures set);

// The share of a template's columns in which it requires (not gray, on) one of the travel
// features (travel_features); 0 for a template without columns or travel features.
float travelling_share(const MotionTemplate& t);

// The examples are a gait when their template requires travel in at least this share of its
// columns: the body travels over most of the motion, not in a step or two of it.
inline constexpr float kGaitTravellingShare = 0.5f;

// The rule's set tells the examples from themselves held still, but another set does this
// many times as clearly (its held-still ratio, each median plus kExactMatchDistance, against
// the rule's set's): the other sees the motion where the rule's set barely does, and
// replaces it. docs/design.md, "Examples alone: the examples walked".
inline constexpr float kClearlyFartherStill = 4.0f;

// A distance this small counts as an exact match when two distances are compared as a
// ratio (an eighth of the smallest threshold from examples alone): a median of 0 would
// otherwise make any ratio infinite.
inline constexpr float kExactMatchDistance = 0.005f;

// Without negatives, the threshold halfway above the largest left-out distance, kept within
// kExamplesOnlyThresholds (pattern_learning.hpp).
float examples_only_threshold(const std::vector<float>& left_out);

struct ExamplesAloneChoice {
    std::size_t chosen = 0;  // index into the candidates
    float threshold = 0;
    std::string why;      // what was chosen and why, in a few words (after the set's name)
    bool exact = false;   // chosen because its examples agree exactly (the threshold not kept within the range)
    bool walked = false;  // chosen because it tells a gait from itself walked (the threshold not kept within the range)
};

// The rule (docs/patterns.md): the rule's set (`rule`, the 39) unless its template does not
// tell the examples from themselves held still (their median distance not apart from the
// left-out examples' that it reaches at all, differs_from_mirror_image's test); then, of the sets whose template
// does, the one where the held-still poses lie farthest, relative to the left-out examples.
// When it does, the set that does so kClearlyFartherStill times as clearly (the farthest of
// several) replaces it.
// When the motion is not its own mirror image (`mirror_negatives`), every set that tells
// the examples from holding still (and the widest) is compared with it on the F1 between
// the left-out examples and their mirror images at its threshold, the higher replacing it.
// Each set's threshold: examples_only_threshold of the left-out distances, at most the
// F1-best cut between them and the held-still poses (and mirror images when negatives),
// and, in a set other than the rule's, at most halfway to the nearest of those; in the
// rule's set below the nearest of them (a pattern must not fire on its performer standing in
// its own pose).
// Then the examples walked: when the examples are a gait (kGaitTravellingShare) and the set
// chosen cannot tell them from themselves walked (it has no gait feature, or their walked
// images lie no farther than kMirrorApartAtLeast in the median), a set whose template is a
// gait and whose walked images lie farther than that replaces it (of several, the one where
// they lie farthest relative to the left-out examples, as the held-still ratio); its
// threshold the F1-best cut between the left-out distances and the walked images and poses
// at rest (and mirror images), at most halfway to the nearest of them.
// Then the examples agreeing exactly: a set in which every left-out example its template
// reaches lies within kExactMatchDistance of it, and whose template tells the examples from
// themselves at rest (the held-still test on `at_rest`), replaces whatever was chosen (of
// several, the template specifying the most entries), its threshold halfway above the
// largest left-out distance (not kept within kExamplesOnlyThresholds), at most the cut
// against the poses at rest (and mirror images) and halfway to the nearest of them.
// docs/patterns.md, "Several performers, examples alone".
ExamplesAloneChoice choose_examples_alone(std::span<const ExamplesAloneCandidate> candidates, PatternFeatures rule,
                                          PatternFeatures widest, bool mirror_negatives);

}  // namespace kinedex
