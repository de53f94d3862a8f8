#include "kinedex/core/offline/index.hpp"

namespace kinedex {

std::size_t SetIndex::nonempty_lists() const {
    std::size_t n = 0;
    for (std::size_t c = 0; c + 1 < list_begin.size(); ++c) n += list_begin[c + 1] > list_begin[c];
    return n;
}

std::size_t Index::frames() const {
    std::size_t n = 0;
    for (const auto& m : motions) n += static_cast<std::size_t>(m.frames);
    return n;
}

namespace {

std::uint32_t pair_key(FeatureCode a, FeatureCode b) {
    return static_cast<std::uint32_t>(a) << 16 | b;
}

std::size_t pair_slot(const std::vector<SetIndex::PairSlot>& slots, std::uint32_t key) {
    const std::size_t mask = slots.size() - 1;
    std::size_t i = (key * 0x9E3779B1u) & mask;
    while (slots[i].key != key && slots[i].key != SetIndex::PairSlot::kEmpty) i = (i + 1) & mask;
    return i;
}

// The pair lists of every consecutive pair of segments within a motion, in two passes:
// count per pair, then fill in motion and segment order (so each list comes out sorted).
void build_pairs(SetIndex& set) {
    std::size_t pairs = 0;
    for (const auto& seq : set.segments) pairs += seq.empty() ? 0 : seq.size() - 1;
    std::size_t size = 16;
    while (size < 2 * pairs) size *= 2;  // room for every pair being distinct
    set.pair_slots.assign(size, {});
    for (const auto& seq : set.segments)
        for (std::size_t k = 0; k + 1 < seq.size(); ++k) {
            const std::uint32_t key = pair_key(seq[k].code, seq[k + 1].code);
            SetIndex::PairSlot& slot = set.pair_slots[pair_slot(set.pair_slots, key)];
            slot.key = key;
            ++slot.end;  // the count, for now
        }
    // Again, sized by the distinct pairs (far fewer than pairs), so that a lookup stays in cache.
    std::size_t distinct = 0;
    for (const auto& slot : set.pair_slots) distinct += slot.key != SetIndex::PairSlot::kEmpty;
    std::size_t compact = 16;
    while (compact < 2 * distinct) compact *= 2;
    std::vector<SetIndex::PairSlot> counted(compact);
    for (const auto& slot : set.pair_slots)
        if (slot.key != SetIndex::PairSlot::kEmpty) counted[pair_slot(counted, slot.key)] = slot;
    set.pair_slots = std::move(counted);
    std::uint32_t offset = 0;
    for (auto& slot : set.pair_slots) {
        const std::uint32_t count = slot.end;
        slot.begin = slot.end = offset;  // end advances as the list fills
        offset += count;
    }
    set.pair_entries.resize(offset);
    for (std::uint32_t m = 0; m < set.segments.size(); ++m) {
        const SegmentSequence& seq = set.segments[m];
        for (std::uint32_t k = 0; k + 1 < seq.size(); ++k) {
            SetIndex::PairSlot& slot =
                set.pair_slots[pair_slot(set.pair_slots, pair_key(seq[k].code, seq[k + 1].code))];
            set.pair_entries[slot.end++] = {set.code_base[m] + k, m};
        }
    }
}

}  // namespace

std::span<const SetIndex::PairEntry> SetIndex::pair_list(FeatureCode a, FeatureCode b) const {
    if (pair_slots.empty()) return {};
    const PairSlot& slot = pair_slots[pair_slot(pair_slots, pair_key(a, b))];
    return {pair_entries.data() + slot.begin, pair_entries.data() + slot.end};
}

void rebuild_lists(SetIndex& set, int bits) {
    const std::size_t codes = std::size_t{1} << bits;
    set.list_begin.assign(codes + 1, 0);
    std::size_t total = 0;
    for (const auto& seq : set.segments) {
        total += seq.size();
        for (const Segment& s : seq) ++set.list_begin[s.code + 1];
    }
    for (std::size_t c = 0; c < codes; ++c) set.list_begin[c + 1] += set.list_begin[c];
    set.entries.resize(total);
    set.codes.clear();
    set.starts.clear();
    set.codes.reserve(total + set.segments.size());
    set.starts.reserve(total + set.segments.size());
    set.code_base.clear();
    for (const auto& seq : set.segments) {
        set.code_base.push_back(static_cast<std::uint32_t>(set.codes.size()));
        for (const Segment& s : seq) {
            set.codes.push_back(s.code);
            set.starts.push_back(s.start);
        }
        set.codes.push_back(SetIndex::kNoCode);
        set.starts.push_back(seq.empty() ? 0 : seq.back().start + seq.back().length);
    }
    std::vector<std::uint32_t> fill(set.list_begin.begin(), set.list_begin.end() - 1);
    // Motion by motion, segment by segment: every list comes out sorted.
    for (std::uint32_t m = 0; m < set.segments.size(); ++m)
        for (std::uint32_t k = 0; k < set.segments[m].size(); ++k)
            set.entries[fill[set.segments[m][k].code]++] = make_ref(m, k);
    build_pairs(set);
}

namespace {
template <class Code>
std::vector<TemplateRun> runs_of(std::span<const Code> frames) {
    std::vector<TemplateRun> runs;
    for (std::size_t f = 0; f < frames.size(); ++f) {
        if (runs.empty() || frames[f] != runs.back().code) runs.push_back({0, frames[f]});
        ++runs.back().length;
    }
    return runs;
}
}  // namespace

std::vector<TemplateRun> template_runs(std::span<const TemplateCode> frames) {
    return runs_of(frames);
}

std::vector<TemplateRun> direction_runs(std::span<const DirectionCode> frames) {
    std::vector<DirectionCode> twelve(frames.begin(), frames.end());
    for (DirectionCode& c : twelve) c &= kDirectionTwelveMask;
    return runs_of(std::span<const DirectionCode>(twelve));
}

std::vector<TemplateRun> hand_runs(std::span<const DirectionCode> frames) {
    std::vector<DirectionCode> eight(frames.begin(), frames.end());
    for (DirectionCode& c : eight) c = c >> kDirectionFeatureCount & ((DirectionCode{1} << kHandFeatureCount) - 1);
    return runs_of(std::span<const DirectionCode>(eight));
}

std::vector<TemplateRun> gait_runs(std::span<const DirectionCode> frames) {
    std::vector<DirectionCode> three(frames.begin(), frames.end());
    for (DirectionCode& c : three) c = c >> kGestureFeatureCount & ((DirectionCode{1} << kGaitFeatureCount) - 1);
    return runs_of(std::span<const DirectionCode>(three));
}

std::vector<TemplateRun> step_runs(std::span<const DirectionCode> frames) {
    std::vector<DirectionCode> one(frames.begin(), frames.end());
    for (DirectionCode& c : one) c = c >> kQuickStepBit & ((DirectionCode{1} << kCadenceFeatureCount) - 1);
    return runs_of(std::span<const DirectionCode>(one));
}

std::vector<TemplateRun> swing_runs(std::span<const DirectionCode> frames) {
    std::vector<DirectionCode> two(frames.begin(), frames.end());
    for (DirectionCode& c : two) c = c >> kForearmSwingBit & ((DirectionCode{1} << kSwingFeatureCount) - 1);
    return runs_of(std::span<const DirectionCode>(two));
}

void segment_all_sets(MotionFeatures& m) {
    for (int s = 0; s < kSetCount; ++s) m.segments[s] = segment(m.codes, static_cast<FeatureSet>(s));
}

Index build_index(const std::vector<MotionFeatures>& motions, std::array<bool, kSetCount> sets) {
    Index index;
    for (int s = 0; s < kSetCount; ++s) index.sets[s].present = sets[s];
    index.has_templates = index.has_directions = index.has_hands = index.has_gait = index.has_steps = index.has_swings =
        true;
    append_to_index(index, motions);
    return index;
}

void append_to_index(Index& index, const std::vector<MotionFeatures>& motions) {
    for (const auto& m : motions) {
        index.motions.push_back(m.motion);
        if (m.templates.size() != m.codes.size()) index.has_templates = false;
        if (m.directions.size() != m.codes.size())
            index.has_directions = index.has_hands = index.has_gait = index.has_steps = index.has_swings = false;
    }
    if (index.has_templates) {
        for (const auto& m : motions) index.templates.push_back(template_runs(m.templates));
    } else {
        index.templates.clear();
    }
    if (index.has_directions) {
        for (const auto& m : motions) index.directions.push_back(direction_runs(m.directions));
    } else {
        index.directions.clear();
    }
    if (index.has_hands) {
        for (const auto& m : motions) index.hands.push_back(hand_runs(m.directions));
    } else {
        index.hands.clear();
    }
    if (index.has_gait) {
        for (const auto& m : motions) index.gait.push_back(gait_runs(m.directions));
    } else {
        index.gait.clear();
    }
    if (index.has_steps) {
        for (const auto& m : motions) index.steps.push_back(step_runs(m.directions));
    } else {
        index.steps.clear();
    }
    if (index.has_swings) {
        for (const auto& m : motions) index.swings.push_back(swing_runs(m.directions));
    } else {
        index.swings.clear();
    }
    for (int s = 0; s < kSetCount; ++s) {
        SetIndex& set = index.sets[s];
        if (!set.present) continue;
        for (const auto& m : motions)
            set.segments.push_back(m.segments[s].empty() && !m.codes.empty()
                                       ? segment(m.codes, static_cast<FeatureSet>(s))
                                       : m.segments[s]);
        rebuild_lists(set, kSetSize[s]);
    }
}

}  // namespace kinedex
