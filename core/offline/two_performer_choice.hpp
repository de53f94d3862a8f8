// The threshold of a template learned from two performers' examples with negatives
// (docs/patterns.md, "How learn chooses"; docs/design.md, "Two performers: the cut with the
// most room"). With two, each example left out with its performer is measured against a
// template of the other performer's takes alone, and a performer never seen is measured
// against the template of both: its distances lie nearer or farther by a shift nothing in
// two performers' distances tells. The F1-best cut rests on one clip at its edge (the
// farthest example it keeps or the nearest negative it rejects), within the noise of a
// dozen examples; of it and the cuts one clip away from it, the one with the most room up
// to the next distance takes the largest shift either way.
#pragma once
#include <span>

namespace kinedex {

// How many clips a cut may lie from the F1-best cut (examples it finds or misses besides,
// negatives it lets in or rejects besides) to be weighed by its room: one clip is within
// the noise of two performers' examples.
inline constexpr long kTwoPerformerCutClipsMoved = 1;

// A threshold between the examples' distances and the negatives' (MT distances; a clip is
// hit at or below it). Cuts lie at each distinct finite distance; the F1-best is
// choose_threshold's (the lowest of the highest F1). Of the cuts that find or let in at most
// kTwoPerformerCutClipsMoved clips more or fewer than it, the one with the widest room up to
// the next distance (a tie keeps the lower cut), halfway into that room (past the largest
// distance, as choose_threshold does, a quarter of it and 0.005). Examples given.
float two_performer_threshold(std::span<const float> examples, std::span<const float> negatives);

}  // namespace kinedex
