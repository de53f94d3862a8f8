// Where an indexed motion's columns match a template's first keyframe, from the index's
// inverted lists (spec §7.5 step 2): the union of the lists of every code of the
// keyframe's feature set that matches it, converted to columns. Search then visits only
// those columns and the ones its keyframe chain stays alive over (search_columns), instead
// of every column of every motion.
#pragma once
#include <optional>
#include <vector>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/runtime/keyframes.hpp"

namespace kinedex {

// Per motion of the index, its columns (every k-th frame, k from the motion's rate)
// matching `key`, sorted and disjoint. Nothing (std::nullopt) for a keyframe the lists
// cannot answer: a template in the 39-feature set, or a feature set the index lacks.
std::optional<std::vector<std::vector<ColumnRange>>> keyframe_columns(const Index& index, PatternFeatures features,
                                                                      const Keyframe& key);

}  // namespace kinedex
