#include "kinedex/core/offline/pattern_search.hpp"

#include <algorithm>
#include <cassert>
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

std::vector<PatternCode> directional_codes(std::span<const TemplateCode> templates,
                                           std::span<const DirectionCode> directions) {
    assert(templates.size() == directions.size());
    std::vector<PatternCode> out(templates.size());
    for (std::size_t f = 0; f < out.size(); ++f)
        out[f] = PatternFrame{0, templates[f], directions[f]}.code(PatternFeatures::directional51);
    return out;
}

std::vector<PatternCode> pattern_codes(PatternFeatures set, const Poses& poses, const BodyUnits& units) {
    if (set == PatternFeatures::templates39) return compute_template_features(poses, units);
    if (set == PatternFeatures::directional51)
        return directional_codes(compute_template_features(poses, units), compute_direction_features(poses, units));
    if (set == PatternFeatures::gestures20 || set == PatternFeatures::gait11 || set == PatternFeatures::gait12 ||
        set == PatternFeatures::gestures22) {
        const std::vector<DirectionCode> d = compute_direction_features(poses, units);
        std::vector<PatternCode> out(d.size());
        for (std::size_t f = 0; f < out.size(); ++f) out[f] = PatternFrame{0, 0, d[f]}.code(set);
        return out;
    }
    return relational_codes(compute_features(poses, units));
}

float min_distance(const MotionTemplate& p, const std::vector<PatternCode>& columns) {
    MtMatcher m(p);
    float best = std::numeric_limits<float>::infinity();
    std::int64_t s;
    for (PatternCode c : columns) best = std::min(best, m.push(c, s));
    return best;
}

std::vector<PatternHit> search_pattern(const MotionTemplate& p, std::span<const PatternCode> frames, double fps,
                                       TemplateGating gating) {
    const int k = decimation_for(fps);
    const std::vector<PatternCode> columns = decimate(frames, k);
    GatedTemplate g(p, gate_for(p, gating));
    return search_columns(g, columns, k, openings_for(g.gate(), columns));
}

std::vector<ColumnRange> openings_for(const KeyframeGate& gate, std::span<const PatternCode> columns) {
    if (gate.empty()) return {{0, static_cast<std::int64_t>(columns.size())}};
    return matching_columns(gate.keyframes().front(), columns);
}

std::vector<PatternHit> search_columns(GatedTemplate& g, std::span<const PatternCode> columns, int k,
                                       std::span<const ColumnRange> openings) {
    g.reset();
    std::vector<PatternHit> hits;
    const auto n = static_cast<std::int64_t>(columns.size());
    const auto earlier = [&](std::int64_t c) { return columns[static_cast<std::size_t>(c)]; };
    std::int64_t next = 0;  // the first column not yet visited
    for (const ColumnRange& r : openings) {
        // Through the range, and on past it while the gate stays open.
        for (std::int64_t c = std::max(r.begin, next); c < n;) {
            PatternHit h;
            bool fired;
            const bool open = g.push(columns[static_cast<std::size_t>(c)], c, c * k, k, earlier, h, fired);
            if (fired) hits.push_back(h);
            ++c;
            next = c;
            if (!open && c >= r.end) break;
        }
    }
    return hits;
}

std::vector<ColumnRange> matching_columns(const Keyframe& key, std::span<const PatternCode> columns) {
    std::vector<ColumnRange> out;
    for (std::size_t c = 0; c < columns.size(); ++c)
        if (keyframe_matches(key, columns[c])) {
            const auto at = static_cast<std::int64_t>(c);
            if (!out.empty() && out.back().end == at)
                out.back().end = at + 1;
            else
                out.push_back({at, at + 1});
        }
    return out;
}

}  // namespace kinedex
