#include "kinedex/core/offline/pattern_search.hpp"

#include <algorithm>
#include <limits>

#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/mt_matcher.hpp"
#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex {

std::vector<PatternCode> decimate(std::span<const PatternCode> frames, int k) {
    std::vector<PatternCode> out;
    out.reserve(frames.size() / k + 1);
    for (std::size_t f = 0; f < frames.size(); f += k) out.push_back(frames[f]);
    return out;
}

std::vector<PatternCode> decimate(std::span<const FrameCodes> frames, int k) {
    std::vector<PatternCode> out;
    out.reserve(frames.size() / k + 1);
    for (std::size_t f = 0; f < frames.size(); f += k) out.push_back(combined_code(frames[f]));
    return out;
}

std::vector<PatternCode> relational_codes(std::span<const FrameCodes> frames) {
    std::vector<PatternCode> out(frames.size());
    for (std::size_t f = 0; f < frames.size(); ++f) out[f] = combined_code(frames[f]);
    return out;
}

std::vector<PatternCode> pattern_codes(PatternFeatures set, const Poses& poses, const BodyUnits& units) {
    if (set == PatternFeatures::templates39) return compute_template_features(poses, units);
    return relational_codes(compute_features(poses, units));
}

float min_distance(const MotionTemplate& p, const std::vector<PatternCode>& columns) {
    MtMatcher m(p);
    float best = std::numeric_limits<float>::infinity();
    std::int64_t s;
    for (PatternCode c : columns) best = std::min(best, m.push(c, s));
    return best;
}

std::vector<PatternHit> search_pattern(const MotionTemplate& p, std::span<const PatternCode> frames, double fps) {
    PatternTracker tracker(p, fps);
    std::vector<PatternHit> hits;
    PatternHit h;
    for (std::size_t f = 0; f < frames.size(); ++f)
        if (tracker.push(frames[f], static_cast<std::int64_t>(f), h)) hits.push_back(h);
    return hits;
}

}  // namespace kinedex
