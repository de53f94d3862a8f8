#include "kinedex/core/offline/index_frames.hpp"

#include <cassert>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex {

std::vector<FrameCodes> frames_of(const Index& index, std::uint32_t motion) {
    std::vector<FrameCodes> out(static_cast<std::size_t>(index.motions.at(motion).frames));
    for (int s = 0; s < kSetCount; ++s) {
        if (!index.sets[s].present) throw Error("the index lacks a feature set (index all three)");
        for (const Segment& seg : index.sets[s].segments[motion])
            for (std::int32_t f = seg.start; f < seg.start + seg.length; ++f) out[f][s] = seg.code;
    }
    return out;
}

std::vector<TemplateCode> template_frames_of(const Index& index, std::uint32_t motion) {
    if (!index.has_templates) throw Error("the index has no 39-feature runs (built before them: rebuild it)");
    std::vector<TemplateCode> out;
    out.reserve(static_cast<std::size_t>(index.motions.at(motion).frames));
    for (const TemplateRun& r : index.templates.at(motion)) out.insert(out.end(), r.length, r.code);
    return out;
}

namespace {

// The twelve's runs, then the eight hand features' runs above them.
std::vector<PatternCode> gesture_frames_of(const Index& index, std::uint32_t motion) {
    if (!index.has_directions || !index.has_hands)
        throw Error("the index has no gestures20 runs (built before them: rebuild it)");
    std::vector<PatternCode> out(static_cast<std::size_t>(index.motions.at(motion).frames));
    std::size_t f = 0;
    for (const TemplateRun& r : index.directions.at(motion))
        for (std::int32_t i = 0; i < r.length; ++i) out[f++] = r.code;
    assert(f == out.size());
    f = 0;
    for (const TemplateRun& r : index.hands.at(motion))
        for (std::int32_t i = 0; i < r.length; ++i) out[f++] |= r.code << kDirectionFeatureCount;
    assert(f == out.size());
    return out;
}

// The twelve's runs (their bits 0-7), then the three gait features' runs above them.
std::vector<PatternCode> gait_frames_of(const Index& index, std::uint32_t motion) {
    if (!index.has_directions || !index.has_gait)
        throw Error("the index has no gait11 runs (built before them: rebuild it)");
    std::vector<PatternCode> out(static_cast<std::size_t>(index.motions.at(motion).frames));
    std::size_t f = 0;
    for (const TemplateRun& r : index.directions.at(motion))
        for (std::int32_t i = 0; i < r.length; ++i) out[f++] = r.code & kGaitTravel;
    assert(f == out.size());
    f = 0;
    for (const TemplateRun& r : index.gait.at(motion))
        for (std::int32_t i = 0; i < r.length; ++i) out[f++] |= r.code << kGaitFirstBit;
    assert(f == out.size());
    return out;
}

// An optional section's runs, one code per frame, set from bit `first` up in `out`'s codes.
void add_runs_above(std::vector<PatternCode>& out, const std::vector<TemplateRun>& runs, int first) {
    std::size_t f = 0;
    for (const TemplateRun& r : runs)
        for (std::int32_t i = 0; i < r.length; ++i) out[f++] |= r.code << first;
    assert(f == out.size());
}

// gait11's, then quick steps' runs above them.
std::vector<PatternCode> gait12_frames_of(const Index& index, std::uint32_t motion) {
    if (!index.has_steps) throw Error("the index has no gait12 runs (built before them: rebuild it)");
    std::vector<PatternCode> out = gait_frames_of(index, motion);
    add_runs_above(out, index.steps.at(motion), kCadenceBit);
    return out;
}

// gestures20's, then the forearm swings' runs above them.
std::vector<PatternCode> gestures22_frames_of(const Index& index, std::uint32_t motion) {
    if (!index.has_swings) throw Error("the index has no gestures22 runs (built before them: rebuild it)");
    std::vector<PatternCode> out = gesture_frames_of(index, motion);
    add_runs_above(out, index.swings.at(motion), kSwingBit);
    return out;
}

}  // namespace

std::vector<PatternCode> pattern_frames_of(const Index& index, std::uint32_t motion, PatternFeatures set) {
    assert(set != PatternFeatures::relational31);
    if (set == PatternFeatures::gestures20) return gesture_frames_of(index, motion);
    if (set == PatternFeatures::gait11) return gait_frames_of(index, motion);
    if (set == PatternFeatures::gait12) return gait12_frames_of(index, motion);
    if (set == PatternFeatures::gestures22) return gestures22_frames_of(index, motion);
    std::vector<PatternCode> out = template_frames_of(index, motion);
    if (set != PatternFeatures::directional51) return out;
    if (!index.has_directions) throw Error("the index has no direction-feature runs (built before them: rebuild it)");
    std::size_t f = 0;
    for (const TemplateRun& r : index.directions.at(motion))
        for (std::int32_t i = 0; i < r.length; ++i, ++f)
            out[f] = PatternFrame{0, out[f], r.code}.code(PatternFeatures::directional51);
    return out;
}

}  // namespace kinedex
