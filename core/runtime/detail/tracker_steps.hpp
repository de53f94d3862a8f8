// What the feature trackers (the 39's, the direction tracker's) share per frame: a bit's
// hysteresis and a window's length in frames. Private to core/runtime.
#pragma once
#include <algorithm>
#include <cmath>

namespace kinedex {

// Hysteresis (spec §3.8) on bit `bit` of a code: a bit that is off turns on by the strict
// test, one that is on stays on by the lenient one; `state` keeps the bit, `out` gets it.
template <class Code>
inline void robust(Code& state, Code& out, int bit, bool strict, bool lenient) {
    const auto m = static_cast<Code>(Code{1} << bit);
    const bool on = (state & m) ? lenient : strict;
    state = static_cast<Code>(on ? (state | m) : (state & ~m));
    out = static_cast<Code>(on ? (out | m) : out);
}

// The frames a window of `seconds` spans at `fps` (at least one).
inline int window_for(double fps, double seconds) {
    return std::max(1, static_cast<int>(std::ceil(fps * seconds - 1e-9)));
}

}  // namespace kinedex
