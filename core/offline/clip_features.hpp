// The features of a motion read from a file: as an index entry, and as a clip
// FILE@START:END (or FILE@1.5s:3.2s), the whole file's features restricted to the clip, so
// that velocities and hysteresis see the frames before START.
#pragma once
#include <span>
#include <string>
#include <vector>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

// A motion as the index stores it: its 31 features (`codes`, computed by the caller, who
// may have them already), its 39, its twelve direction features and its segments in every set.
MotionFeatures index_entry(const std::string& path, const LoadedMotion& motion, std::vector<FrameCodes> codes);

struct ClipFeatures {
    LoadedMotion motion;
    std::vector<FrameCodes> all;  // every frame of the file
    int start = 0, end = 0;
    std::span<const FrameCodes> codes() const { return {all.data() + start, static_cast<std::size_t>(end - start)}; }
};

// Throws InputError for a bad clip text, file, or a range beyond the file.
ClipFeatures clip_features(const std::string& clip_text, const LoadOptions& options);

// The clip's motion-template columns in a pattern's feature set, decimated for its rate
// (decimation_for): what a template is learned from.
std::vector<PatternCode> template_columns(const ClipFeatures& clip, PatternFeatures set);

}  // namespace kinedex
