// The gap around a template's threshold, and the choice it settles (docs/patterns.md, "How
// learn chooses"; docs/design.md, "The widest gap"). A performer never seen is a new
// style: its distances to a template are shifted as a whole (every entry it does
// differently counts against it), and nothing in the training performers says how far. Of
// two candidates that get equally few clips wrong, the one whose threshold lies in the
// wider gap between its examples and its negatives takes the larger shift before it misses
// the new performer or lets a negative in.
#pragma once
#include <span>

namespace kinedex {

// Float rounding of an MT distance, relative: numerical only (a sum of a few hundred
// entries in float), far below one entry of any template.
inline constexpr float kHalfwayRounding = 1e-5f;

// The nearest negative beyond `threshold` less the farthest example within it (MT
// distances; none within counts as 0, none beyond as infinity).
float threshold_gap(std::span<const float> examples, std::span<const float> negatives, float threshold);

// Whether a candidate with `errors` clips wrong and gap `gap` is preferred to one with
// `than_errors` and `than_gap`: fewer wrong, then a wider gap. Not on a tie (the earlier
// candidate stays).
bool widest_gap_first(int errors, float gap, int than_errors, float than_gap);

// The threshold cut by the same measure (docs/patterns.md, "How learn chooses"): of every
// cut at an example's or a negative's distance, the fewest clips wrong (examples beyond,
// negatives within) and, of those, the widest gap; halfway from the cut to the next
// distance, as choose_threshold places an F1-best cut (a tie keeps the lower cut). Where
// the F1-best cut lets negatives in to find one example more, the new performer's
// examples lie near any cut and its negatives do not follow the training ones: one
// measure for the cut and the choice. 0.1 without a finite distance.
// Raised by kHalfwayRounding (relative): distances are mismatched entries over a
// template's entries, so halfway between two of them is a distance a clip can have, and a
// clip exactly there is within (`distance <= threshold`) whichever way float rounding
// of the sums went; never raised to the next distance (distances of templates with other
// entry counts can lie closer than the rounding).
float widest_gap_threshold(std::span<const float> examples, std::span<const float> negatives);

}  // namespace kinedex
