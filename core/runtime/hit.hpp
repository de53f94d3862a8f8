// A hit of a query or a segment pattern, in a motion's own frames.
#pragma once
#include <cstdint>

namespace kinedex {

// [start, end), fire = first frame of the last matched segment (where a live matcher
// fires); motion: the index's motion number (0 live).
struct Hit {
    std::uint32_t motion = 0;
    std::int32_t start = 0, end = 0, fire = 0;
    double score = 0;
    friend bool operator==(const Hit& a, const Hit& b) {
        return a.motion == b.motion && a.start == b.start && a.end == b.end && a.fire == b.fire;
    }
};

}  // namespace kinedex
