// Which features of a pattern set say that something moves (a velocity, a travel, a turn,
// steps) rather than where the body is: all of them are off in a body held at rest. Of
// those, which say the body travels, and which say how the feet carry it (its gait).
#pragma once
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

// The features of `set` that say something moves, as a code (feature f as bit f): by their
// names (the command-line contract), those naming a speed (`_fast`), a motion (`moving`,
// `approaching`, `rising`, `lowering`, `waving`), a turn (`turning`, `turned`) or a gait
// (`flight`, `quick_steps`, `no_foot_planted`).
PatternCode motion_features(PatternFeatures set);

// The features of `set` that say the body travels relative to its facing: those named
// `moving_forward`, `moving_backward`, `moving_left` and `moving_right` (the direction
// tracker's; a hand's `rhand_moving_forward` is not one). 0 in a set without them.
PatternCode travel_features(PatternFeatures set);

// The features of `set` that say how the feet carry the body, beyond its path: those named
// `travelling_fast`, `no_foot_planted`, `flight` and `quick_steps` (gait11's and gait12's).
// All off, a run's path is the same path walked. 0 in a set without them.
PatternCode gait_features(PatternFeatures set);

}  // namespace kinedex
