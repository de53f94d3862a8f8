#include "core/index.hpp"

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
}

std::vector<TemplateRun> template_runs(std::span<const TemplateCode> frames) {
    std::vector<TemplateRun> runs;
    for (std::size_t f = 0; f < frames.size(); ++f) {
        if (runs.empty() || frames[f] != runs.back().code) runs.push_back({0, frames[f]});
        ++runs.back().length;
    }
    return runs;
}

Index build_index(const std::vector<MotionFeatures>& motions, std::array<bool, kSetCount> sets) {
    Index index;
    for (int s = 0; s < kSetCount; ++s) index.sets[s].present = sets[s];
    index.has_templates = true;
    append_to_index(index, motions);
    return index;
}

void append_to_index(Index& index, const std::vector<MotionFeatures>& motions) {
    for (const auto& m : motions) {
        index.motions.push_back(m.motion);
        if (m.templates.size() != m.codes.size()) index.has_templates = false;
    }
    if (index.has_templates) {
        for (const auto& m : motions) index.templates.push_back(template_runs(m.templates));
    } else {
        index.templates.clear();
    }
    for (int s = 0; s < kSetCount; ++s) {
        SetIndex& set = index.sets[s];
        if (!set.present) continue;
        for (const auto& m : motions) set.segments.push_back(segment(m.codes, static_cast<FeatureSet>(s)));
        rebuild_lists(set, kSetSize[s]);
    }
}

}  // namespace kinedex
