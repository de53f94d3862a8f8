// Which features of a pattern set say that something moves (a velocity, a travel, a turn,
// steps) rather than where the body is: all of them are off in a body held at rest.
#pragma once
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

// The features of `set` that say something moves, as a code (feature f as bit f): by their
// names (the command-line contract), those naming a speed (`_fast`), a motion (`moving`,
// `approaching`, `rising`, `lowering`, `waving`), a turn (`turning`, `turned`) or a gait
// (`flight`, `quick_steps`, `no_foot_planted`).
PatternCode motion_features(PatternFeatures set);

}  // namespace kinedex
