#include "kinedex/core/offline/clip_features.hpp"

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/mt_matcher.hpp"
#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex {

MotionFeatures index_entry(const std::string& path, const LoadedMotion& m, std::vector<FrameCodes> codes) {
    MotionFeatures out{{path, m.poses.frames, m.poses.fps},
                       std::move(codes),
                       compute_template_features(m.poses, m.units),
                       {},
                       compute_direction_features(m.poses, m.units)};
    segment_all_sets(out);
    return out;
}

ClipFeatures clip_features(const std::string& clip_text, const LoadOptions& options) {
    const Clip given = parse_clip(clip_text);
    ClipFeatures c;
    c.motion = load_motion(given.file, options);
    const Clip clip = given.at_rate(c.motion.poses.fps);
    c.all = compute_features(c.motion.poses, c.motion.units);
    c.start = clip.start;
    c.end = clip.end ? *clip.end : c.motion.poses.frames;
    if (c.end > c.motion.poses.frames)
        throw InputError(clip_text + ": clip ends at frame " + std::to_string(c.end) + " but the file has " +
                         std::to_string(c.motion.poses.frames) + " frames");
    return c;
}

std::vector<PatternCode> template_columns(const ClipFeatures& c, PatternFeatures set) {
    const int k = decimation_for(c.motion.poses.fps);
    if (set == PatternFeatures::relational31) return decimate(c.codes(), k);
    // The clip's frames of the whole motion's features: velocities and hysteresis carry in.
    const auto all = pattern_codes(set, c.motion.poses, c.motion.units);
    return decimate(
        std::span(all).subspan(static_cast<std::size_t>(c.start), static_cast<std::size_t>(c.end - c.start)), k);
}

}  // namespace kinedex
