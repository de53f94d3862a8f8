// The per-frame features of an indexed motion, recovered exactly from its segment tables
// (each segment is a run of one code), so pattern search needs no motion files.
#pragma once
#include <vector>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

// Needs all three sets in the index; throws Error otherwise.
std::vector<FrameCodes> frames_of(const Index& index, std::uint32_t motion);
// Every frame's 39 features; needs the index's template runs (Error otherwise).
std::vector<TemplateCode> template_frames_of(const Index& index, std::uint32_t motion);
// Every frame's code in a template feature set (templates39, directional51, gestures20,
// gait11, gait12 or gestures22);
// needs the index's runs of it (Error otherwise).
std::vector<PatternCode> pattern_frames_of(const Index& index, std::uint32_t motion, PatternFeatures set);

}  // namespace kinedex
