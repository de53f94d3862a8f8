#include "kinedex/core/runtime/segment_pattern_bank.hpp"

#include <map>
#include <tuple>

namespace kinedex {

SegmentPatternBank::SegmentPatternBank(const std::vector<Pattern>& patterns, double fps) {
    struct Collected {
        std::map<std::uint32_t, std::vector<PairStart>> pairs;
        std::map<std::uint32_t, std::vector<std::uint32_t>> singles;
        std::map<std::vector<FeatureCode>, std::int32_t> first_runs;  // a fuzzy first element's vectors -> its tracker
        std::vector<FirstRun> trackers;                               // in that order
        std::vector<std::uint32_t> fuzzy_seconds;                     // the second elements of those patterns
        bool fuzzy = false;                                           // a pattern with a fuzzy element
        std::size_t chained = 0;                                      // elements a chain may wait at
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
        const bool adaptive = sp.mode == QueryMode::adaptive;
        for (std::uint32_t k = 0; k < n; ++k) {
            const auto begin = static_cast<std::uint32_t>(alternatives_.size());
            if (k < sp.alternatives.size())
                alternatives_.insert(alternatives_.end(), sp.alternatives[k].begin(), sp.alternatives[k].end());
            const auto end = static_cast<std::uint32_t>(alternatives_.size());
            const auto flags = static_cast<std::uint8_t>((k == n - 1 ? kLast : 0) | (end > begin ? kFuzzy : 0));
            elements_.push_back({sp.values[k], flags, 0, rule});
            alternative_range_.push_back({begin, end});
            first_run_of_.push_back(-1);
        }
        for (std::uint32_t k = 0; k + 1 < n; ++k) {
            Element& e = elements_[first + k];
            e.waiting = static_cast<std::uint8_t>((elements_[first + k + 1].flags & kFuzzy ? kNextFuzzy : 0) |
                                                  (adaptive && (e.flags & kFuzzy) ? kStays : 0));
        }
        rule_first_.push_back(first);
        rule_length_.push_back(n);
        c.fuzzy = c.fuzzy || has_alternatives(sp);
        const std::vector<FeatureCode> firsts = element_vectors(sp, 0);
        if (n == 1) {
            for (FeatureCode a : firsts) c.singles[a].push_back(first);
        } else {
            std::uint32_t second = first + 1;
            if (adaptive && firsts.size() > 1) {
                const auto [it, fresh] = c.first_runs.try_emplace(firsts, static_cast<std::int32_t>(c.trackers.size()));
                if (fresh) c.trackers.push_back({first});
                first_run_of_[second] = it->second;  // within the group, made absolute below
                c.fuzzy_seconds.push_back(second);
                second |= kFuzzyFirst;
            }
            for (FeatureCode a : firsts)
                for (FeatureCode b : element_vectors(sp, 1))
                    c.pairs[pair_key(a, b)].push_back({second, adaptive ? timing.lead : 0});
        }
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
            g.fuzzy = c.fuzzy;
            const auto runs = static_cast<std::int32_t>(first_runs_.size());
            g.first_runs = {static_cast<std::uint32_t>(runs), static_cast<std::uint32_t>(runs + c.trackers.size())};
            first_runs_.insert(first_runs_.end(), c.trackers.begin(), c.trackers.end());
            for (std::uint32_t second : c.fuzzy_seconds) first_run_of_[second] += runs;
            g.pairs = append(c.pairs, pairs_, pair_starts_);
            g.singles = append(c.singles, singles_, single_elements_);
            for (auto& chains : g.chains) chains.reserve(c.chained);
            groups_.push_back(std::move(g));
        }
    }
    group_begin_[kSetCount] = static_cast<int>(groups_.size());
}

}  // namespace kinedex
