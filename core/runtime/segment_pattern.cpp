#include "kinedex/core/runtime/segment_pattern.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace kinedex {

namespace {

// Saturating: a time too long for an int32 of frames is the longest one (no narrowing).
std::int32_t frames_at(double seconds, double fps) {
    const double frames = std::round(seconds * fps);
    if (!(frames >= 0)) return 0;
    return frames >= 2147483647.0 ? std::numeric_limits<std::int32_t>::max() : static_cast<std::int32_t>(frames);
}

}  // namespace

SegmentTiming timing_at(const SegmentPattern& p, double fps) {
    return {frames_at(p.lead_s, fps), frames_at(p.tail_s, fps), frames_at(p.min_s, fps), frames_at(p.max_s, fps),
            frames_at(p.refractory_s, fps)};
}

void check_segment_pattern(const SegmentPattern& p) {
    const FeatureCode full = full_mask(p.set);
    if (p.values.empty()) throw std::invalid_argument("a segment pattern needs at least one element");
    if (p.mask == 0 || (p.mask & ~full))
        throw std::invalid_argument("the mask names no feature or one outside the set");
    if (p.mode == QueryMode::exact && p.mask != full)
        throw std::invalid_argument("exact patterns look at every feature of the set; use fuzzy or adaptive");
    for (std::size_t k = 0; k < p.values.size(); ++k) {
        if (p.values[k] & ~p.mask)
            throw std::invalid_argument("element " + std::to_string(k) + " sets a feature outside the mask");
        // Adaptive runs are forced only when consecutive elements differ (admissible, §7.3).
        if (p.mode == QueryMode::adaptive && k > 0 && p.values[k] == p.values[k - 1])
            throw std::invalid_argument("adaptive elements " + std::to_string(k - 1) + " and " + std::to_string(k) +
                                        " are equal (not admissible)");
    }
    if (p.lead_s < 0 || p.tail_s < 0 || p.min_s < 0 || p.max_s < 0 || p.refractory_s < 0)
        throw std::invalid_argument("negative time");
    if (p.max_s > 0 && p.max_s < p.min_s) throw std::invalid_argument("duration bounds out of order");
}

}  // namespace kinedex
