#include "kinedex/core/runtime/segment_pattern_bank.hpp"

#include <map>
#include <tuple>

namespace kinedex {

SegmentPatternBank::SegmentPatternBank(const std::vector<Pattern>& patterns, double fps) {
    struct Collected {
        std::map<std::uint32_t, std::vector<PairStart>> pairs;
        std::map<std::uint32_t, std::vector<std::uint32_t>> singles;
        std::size_t chained = 0;  // elements a chain may wait at
    };
    // (set, mask, every segment) -> its patterns' first pairs and single elements
    std::map<std::tuple<int, FeatureCode, bool>, Collected> grouped;
    for (std::size_t p = 0; p < patterns.size(); ++p) {
        const SegmentPattern* segment = patterns[p].segment_pattern();
        if (!segment) continue;  // a motion template: PatternBank's
        const SegmentPattern& sp = *segment;
        check_segment_pattern(sp);
        const auto rule = static_cast<std::uint32_t>(rules_.size());
        const SegmentTiming timing = timing_at(sp, fps);
        rules_.push_back(SegmentFiringRule{timing});
        rule_pattern_.push_back(static_cast<std::uint32_t>(p));
        // Exact patterns look at the whole set, where every segment changes the vector.
        Collected& c = grouped[{static_cast<int>(sp.set), sp.mask, sp.mode == QueryMode::fuzzy}];
        const auto first = static_cast<std::uint32_t>(elements_.size()),
                   n = static_cast<std::uint32_t>(sp.values.size());
        for (std::uint32_t k = 0; k < n; ++k) elements_.push_back({sp.values[k], k == n - 1, rule});
        rule_first_.push_back(first);
        rule_length_.push_back(n);
        if (n == 1)
            c.singles[sp.values[0]].push_back(first);
        else
            c.pairs[pair_key(sp.values[0], sp.values[1])].push_back(
                {first + 1, sp.mode == QueryMode::adaptive ? timing.lead : 0});
        c.chained += n - 1;
    }
    auto append = [](const auto& from, std::vector<Range>& table, auto& elements) {
        Slice slice{static_cast<std::uint32_t>(table.size()), 0};
        for (const auto& [key, list] : from) {
            const auto begin = static_cast<std::uint32_t>(elements.size());
            elements.insert(elements.end(), list.begin(), list.end());
            table.push_back({key, begin, static_cast<std::uint32_t>(elements.size())});
        }
        slice.end = static_cast<std::uint32_t>(table.size());
        return slice;
    };
    for (int s = 0; s < kSetCount; ++s) {
        group_begin_[s] = static_cast<int>(groups_.size());
        for (const auto& [key, c] : grouped) {
            const auto& [set, mask, every] = key;
            if (set != s) continue;
            Group g;
            g.mask = mask;
            g.every_segment = every;
            g.pairs = append(c.pairs, pairs_, pair_starts_);
            g.singles = append(c.singles, singles_, single_elements_);
            for (auto& chains : g.chains) chains.reserve(c.chained);
            groups_.push_back(std::move(g));
        }
    }
    group_begin_[kSetCount] = static_cast<int>(groups_.size());
}

}  // namespace kinedex
