// The inverted-file index of the 2005 paper (spec §7.1): per feature set, the segment table
// and, for each feature vector, the sorted list of the segments that carry it.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "kinedex/core/offline/segmentation.hpp"
#include "kinedex/core/runtime/direction_features.hpp"
#include "kinedex/core/runtime/feature_names.hpp"

namespace kinedex {

// A segment position: motion in the high 32 bits, segment number within the motion in the
// low 32. Integer order is the lexicographic (motion, segment) order, and "+1" moves to the
// next segment of the same motion, so the shifted-list trick works on plain integers.
using SegmentRef = std::uint64_t;
inline SegmentRef make_ref(std::uint32_t motion, std::uint32_t segment) {
    return (static_cast<SegmentRef>(motion) << 32) | segment;
}
inline std::uint32_t ref_motion(SegmentRef r) {
    return static_cast<std::uint32_t>(r >> 32);
}
inline std::uint32_t ref_segment(SegmentRef r) {
    return static_cast<std::uint32_t>(r);
}

struct IndexedMotion {
    std::string path;
    std::int32_t frames = 0;
    double fps = 120.0;
};

// One feature set's inverted file, in compressed-sparse-row form.
struct SetIndex {
    bool present = false;
    std::vector<SegmentSequence> segments;  // per motion
    std::vector<std::uint32_t> list_begin;  // per code, 2^f + 1 offsets into entries
    std::vector<SegmentRef> entries;        // all lists, concatenated
    // Every segment's code, motion after motion, each motion closed by kNoCode: the table
    // that confirms a list's candidates, two bytes a segment and contiguous, so that it
    // stays in cache where the segment table (12 bytes a segment, one array per motion)
    // cost a cache miss per candidate. No query element allows kNoCode, so a match never
    // runs across the end of a motion.
    static constexpr FeatureCode kNoCode = 0xFFFF;
    std::vector<FeatureCode> codes;
    // Beside each code its segment's first frame; beside kNoCode the motion's frame count.
    // Segments tile their motion, so a run of n segments at position i spans frames
    // [starts[i], starts[i + n]).
    std::vector<std::int32_t> starts;
    std::vector<std::uint32_t> code_base;  // per motion, the position of its first segment in codes
    // Pair lists: for each pair of codes (a, b) that follow each other in a motion, the
    // segments a where b follows, in (motion, segment) order, each by its position in
    // `codes` (a candidate's codes are then one load away, not two) and its motion. An
    // exact query starts from the shorter pair list at its rarest element, which holds
    // fewer candidates than that element's list (HDM05 repeated, |Q| = 5: about 400
    // against 1,000). Found through an open-addressing table of the pairs; derived on load
    // like the lists.
    struct PairSlot {
        static constexpr std::uint32_t kEmpty = 0xFFFFFFFF;
        std::uint32_t key = kEmpty, begin = 0, end = 0;
    };
    std::vector<PairSlot> pair_slots;  // a power of two, at most half full
    struct PairEntry {
        std::uint32_t position, motion;
    };
    std::vector<PairEntry> pair_entries;
    std::span<const PairEntry> pair_list(FeatureCode a, FeatureCode b) const;
    std::size_t position(SegmentRef r) const { return code_base[ref_motion(r)] + ref_segment(r); }
    std::size_t segment_count() const { return entries.size(); }
    std::size_t nonempty_lists() const;
    std::span<const SegmentRef> list(FeatureCode code) const {
        return {entries.data() + list_begin[code], entries.data() + list_begin[code + 1]};
    }
    const Segment& segment_at(SegmentRef r) const { return segments[ref_motion(r)][ref_segment(r)]; }
};

// A run of frames with one code of the 39-feature set (spec §6). Not indexed: patterns in
// that set read a motion's frames back from its runs, as 31-feature patterns do from the
// segment tables.
struct TemplateRun {
    std::int32_t length = 0;
    TemplateCode code = 0;
    friend bool operator==(const TemplateRun&, const TemplateRun&) = default;
};
std::vector<TemplateRun> template_runs(std::span<const TemplateCode> frames);
std::vector<TemplateRun> direction_runs(std::span<const DirectionCode> frames);
// The eight hand levels and motions beyond the twelve (the tracker's features 12-19, which
// gestures20 adds), as bits 0-7.
inline constexpr int kHandFeatureCount = kGestureFeatureCount - kDirectionFeatureCount;
std::vector<TemplateRun> hand_runs(std::span<const DirectionCode> frames);
// The three gait features (the tracker's features 20-22, which gait11 adds to bits 0-7 of
// the twelve), as bits 0-2.
std::vector<TemplateRun> gait_runs(std::span<const DirectionCode> frames);
// Quick steps (the tracker's feature 23, which gait12 adds to gait11's), as bit 0.
std::vector<TemplateRun> step_runs(std::span<const DirectionCode> frames);
// The forearm swings (the tracker's features 24-25, which gestures22 adds to gestures20's),
// as bits 0-1.
std::vector<TemplateRun> swing_runs(std::span<const DirectionCode> frames);

struct Index {
    std::vector<IndexedMotion> motions;
    std::array<SetIndex, kSetCount> sets;
    // Per motion, when every motion came with its 39 features (indexes written before
    // them lack the section, and so do their appended motions).
    bool has_templates = false;
    std::vector<std::vector<TemplateRun>> templates;
    // Likewise the runs of the twelve direction features (core/runtime/direction_features.hpp).
    bool has_directions = false;
    std::vector<std::vector<TemplateRun>> directions;
    // And the runs of the eight hand features (hand_runs): with the twelve, every frame's
    // gestures20 code. Indexes written before them lack the section.
    bool has_hands = false;
    std::vector<std::vector<TemplateRun>> hands;
    // And the runs of the three gait features (gait_runs): with the twelve, every frame's
    // gait11 code. Indexes written before them lack the section.
    bool has_gait = false;
    std::vector<std::vector<TemplateRun>> gait;
    // And the runs of quick steps (step_runs): with the twelve and the gait features, every
    // frame's gait12 code. Indexes written before them lack the section.
    bool has_steps = false;
    std::vector<std::vector<TemplateRun>> steps;
    // And the runs of the forearm swings (swing_runs): with the twelve and the hand
    // features, every frame's gestures22 code. Indexes written before them lack the section.
    bool has_swings = false;
    std::vector<std::vector<TemplateRun>> swings;
    std::size_t frames() const;
};

// The features of one motion, ready to index.
struct MotionFeatures {
    IndexedMotion motion;
    std::vector<FrameCodes> codes;
    std::vector<TemplateCode> templates;  // every frame's 39 features, or empty
    // Optional: each set's segments of `codes`, when the caller computed them already (on
    // its threads, with the features: core has none); empty ones are computed here.
    std::array<SegmentSequence, kSetCount> segments;
    std::vector<DirectionCode> directions = {};  // every frame's direction features, or empty
};

// Fills m.segments from m.codes (for callers that segment on their own threads).
void segment_all_sets(MotionFeatures& m);

// Builds in O(frames): segmentation (unless given), then a counting sort of the segments by code.
Index build_index(const std::vector<MotionFeatures>& motions, std::array<bool, kSetCount> sets = {true, true, true});
// Adds motions after the existing ones: their references sort after every old one, so
// each list only grows at its end; nothing already indexed is recomputed.
void append_to_index(Index& index, const std::vector<MotionFeatures>& motions);
// Rebuilds the lists and the code table from the segment tables (after loading or appending).
void rebuild_lists(SetIndex& set, int bits);

}  // namespace kinedex
