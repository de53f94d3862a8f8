// The cuts a template's threshold is chosen among, and where a chosen cut puts the
// threshold: shared by every rule that cuts (choose_threshold, the widest gap's, the two
// performers'). Where none of the distances is finite each rule says what it returns.
#pragma once
#include <cstddef>
#include <span>
#include <vector>

namespace kinedex {

// Every distinct finite distance of the examples and the negatives (MT distances), ascending.
std::vector<float> distinct_cuts(std::span<const float> examples, std::span<const float> negatives);

// The distance after cuts[i]: the next cut; past the last, a quarter more and 0.005.
float next_cut(std::span<const float> cuts, std::size_t i);

// The threshold for a cut at cuts[i]: halfway to next_cut, so that it is not on an edge.
float halfway_past(std::span<const float> cuts, std::size_t i);

}  // namespace kinedex
