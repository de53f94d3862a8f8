#include "kinedex/core/runtime/segment_pattern.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex {

namespace {

// Saturating: a time too long for an int32 of frames is the longest one (no narrowing).
std::int32_t frames_at(double seconds, double fps) {
    const double frames = std::round(seconds * fps);
    if (!(frames >= 0)) return 0;
    return frames >= 2147483647.0 ? std::numeric_limits<std::int32_t>::max() : static_cast<std::int32_t>(frames);
}

}  // namespace

bool element_allows(const SegmentPattern& p, std::size_t k, FeatureCode v) {
    if (p.values[k] == v) return true;
    return k < p.alternatives.size() && std::binary_search(p.alternatives[k].begin(), p.alternatives[k].end(), v);
}

std::vector<FeatureCode> element_vectors(const SegmentPattern& p, std::size_t k) {
    std::vector<FeatureCode> out = {p.values[k]};
    if (k < p.alternatives.size()) out.insert(out.end(), p.alternatives[k].begin(), p.alternatives[k].end());
    return out;
}

SegmentTiming timing_at(const SegmentPattern& p, double fps) {
    return {frames_at(p.lead_s, fps), frames_at(p.tail_s, fps), frames_at(p.min_s, fps), frames_at(p.max_s, fps),
            frames_at(p.refractory_s, fps)};
}

void check_segment_pattern(const SegmentPattern& p) {
    const FeatureCode full = full_mask(p.set);
    if (p.values.empty()) throw Error("a segment pattern needs at least one element");
    if (p.mask == 0 || (p.mask & ~full)) throw Error("the mask names no feature or one outside the set");
    if (p.mode == QueryMode::exact && p.mask != full)
        throw Error("exact patterns look at every feature of the set; use fuzzy or adaptive");
    if (!p.alternatives.empty() && p.alternatives.size() != p.values.size())
        throw Error("alternatives must list one set per element");
    if (p.mode == QueryMode::exact && has_alternatives(p))
        throw Error("exact patterns allow one vector per element; use fuzzy or adaptive");
    for (std::size_t k = 0; k < p.values.size(); ++k) {
        const std::string element = "element " + std::to_string(k);
        for (FeatureCode v : element_vectors(p, k))
            if (v & ~p.mask) throw Error(element + " sets a feature outside the mask");
        if (k < p.alternatives.size()) {
            const auto& a = p.alternatives[k];
            if (!std::is_sorted(a.begin(), a.end()) || std::adjacent_find(a.begin(), a.end()) != a.end() ||
                std::binary_search(a.begin(), a.end(), p.values[k]))
                throw Error(element + "'s alternatives must be sorted and distinct from its vector");
        }
        // Adaptive runs are forced only when consecutive elements share no vector (admissible, §7.3).
        if (p.mode == QueryMode::adaptive && k > 0)
            for (FeatureCode v : element_vectors(p, k))
                if (element_allows(p, k - 1, v))
                    throw Error("adaptive elements " + std::to_string(k - 1) + " and " + std::to_string(k) +
                                " share a vector (not admissible)");
    }
    if (p.lead_s < 0 || p.tail_s < 0 || p.min_s < 0 || p.max_s < 0 || p.refractory_s < 0) throw Error("negative time");
    if (p.max_s > 0 && p.max_s < p.min_s) throw Error("duration bounds out of order");
}

}  // namespace kinedex
