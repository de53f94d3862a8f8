// Segment patterns compiled into one live matcher, indexed by feature vector (the inverted
// list applied to patterns). A chain is a partial match: a pattern's first elements matched
// by the last segments. A segment event touches only the chains under way (each extends
// or ends) and the patterns whose first two elements are the previous segment's vector and
// the new one (found in a table of such pairs, as the index's pair lists), which start a
// chain. Patterns whose first element alone matches cost nothing until their second
// element comes, and frames between segment events cost nothing. A fuzzy element (several
// vectors, spec §7.2) is filed under each of its vectors; an adaptive pattern whose first
// element is fuzzy costs one test per event of its group, to know where that element's run
// began. Its decisions are exactly those of search_segment_pattern.
#pragma once
#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "kinedex/core/runtime/hit.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/core/runtime/segment_pattern.hpp"

namespace kinedex {

class SegmentPatternBank {
public:
    // Takes the patterns of kind `segments` (the others are left to PatternBank); they
    // must outlive the bank. Allocates everything here, nothing per event.
    SegmentPatternBank(const std::vector<Pattern>& patterns, double fps);

    // A segment of `set` starts at frame `start` with feature vector `code` (the online
    // segmenter's event); calls fire(pattern, hit) for each pattern that fires on it.
    template <class Fire>
    void on_segment(FeatureSet set, FeatureCode code, std::int64_t start, Fire&& fire) {
        const int s = static_cast<int>(set);
        for (int g = group_begin_[s]; g < group_begin_[s + 1]; ++g) {
            Group& grp = groups_[g];
            const FeatureCode masked = code & grp.mask;
            // A run-absorbing group sees an event only where its own features change.
            if (!grp.every_segment && masked == grp.previous) continue;
            // Groups without a fuzzy element take the plain path (measured: docs/design.md).
            if (grp.fuzzy)
                event<true>(grp, masked, start, fire);
            else
                event<false>(grp, masked, start, fire);
            grp.current = 1 - grp.current;
            grp.previous = masked;
            grp.previous_start = start;
        }
    }

    bool empty() const { return rules_.empty(); }
    // For each of its patterns, how far its furthest chain under way has come: elements
    // matched over the pattern's elements (0 with none), into per_pattern[pattern] (an
    // entry per pattern of all; the motion templates' entries are left alone).
    void progress(std::span<float> per_pattern) const {
        for (std::size_t r = 0; r < rules_.size(); ++r) per_pattern[rule_pattern_[r]] = 0;
        for (const Group& g : groups_)
            for (const Chain& c : g.chains[g.current]) {
                const std::uint32_t r = elements_[c.next].rule;
                const float done = static_cast<float>(c.next - rule_first_[r]) / static_cast<float>(rule_length_[r]);
                float& out = per_pattern[rule_pattern_[r]];
                out = std::max(out, done);
            }
    }
    // Chains under way after the last event (for benchmarks).
    std::size_t chains() const {
        std::size_t n = 0;
        for (const Group& g : groups_) n += g.chains[g.current].size();
        return n;
    }

private:
    // A chain's flags: the element it needs next allows more vectors than its own; the one
    // before it does and absorbs runs (adaptive), so the chain stays while they go on.
    static constexpr std::uint8_t kNextFuzzy = 1, kStays = 2;
    struct Chain {
        std::uint32_t next;  // the element it needs next
        FeatureCode value;   // that element's vector, at hand (one load less per chain)
        std::uint8_t flags;
        std::int64_t start;  // the frame a hit would start at
    };
    // An element's flags: its pattern's last; fuzzy: it allows the vectors of
    // alternatives_ in its alternative_range_ too.
    static constexpr std::uint8_t kLast = 1, kFuzzy = 2;
    struct Element {
        FeatureCode value;  // its masked feature vector
        std::uint8_t flags;
        std::uint8_t waiting;  // the flags of a chain waiting for the element after it
        std::uint32_t rule;    // its pattern among the bank's
    };
    bool allows(std::uint32_t element, FeatureCode v) const {
        const Element& e = elements_[element];
        if (e.value == v) return true;
        if (!(e.flags & kFuzzy)) return false;
        const auto [begin, end] = alternative_range_[element];
        for (std::uint32_t i = begin; i < end; ++i)
            if (alternatives_[i] == v) return true;
        return false;
    }
    // A pattern's second element (with kFuzzyFirst when its first is fuzzy and absorbs
    // runs: first_run_of_ the tracker), and (adaptive) how far a hit reaches into its first
    // run (0: the whole run), beside it rather than in the pattern's rule: one cache miss
    // less per chain started.
    static constexpr std::uint32_t kFuzzyFirst = 1u << 31;
    struct PairStart {
        std::uint32_t second;
        std::int32_t lead;
    };
    // Where the current run of a fuzzy first element began (adaptive: a run of several
    // events). One per distinct such element of a group, updated on each of its events.
    struct FirstRun {
        std::uint32_t element;  // an element with the vectors of the run
        bool in_run = false;
        std::int64_t start = 0;
    };
    // A key (a vector, or a pair of them) and its elements, [begin, end) of a list.
    struct Range {
        std::uint32_t key, begin, end;
    };
    // A group's part of a table of Ranges sorted by key: [begin, end).
    struct Slice {
        std::uint32_t begin = 0, end = 0;
    };
    // Patterns with one set, mask and mode see the same events.
    struct Group {
        FeatureCode mask = 0;
        bool every_segment = false;     // fuzzy: every segment of the set is an event
        bool fuzzy = false;             // some pattern has a fuzzy element
        FeatureCode previous = 0xFFFF;  // the last event's masked vector (none yet)
        std::int64_t previous_start = 0;
        Slice pairs, singles, first_runs;
        // Chains after the last event, and room for the next event's: each element is in
        // at most one chain, so neither grows past its reserved capacity.
        std::vector<Chain> chains[2];
        int current = 0;
    };
    static std::uint32_t pair_key(FeatureCode a, FeatureCode b) { return std::uint32_t{a} << 16 | b; }
    static const Range* find(const std::vector<Range>& table, Slice slice, std::uint32_t key) {
        const auto first = table.begin() + slice.begin, last = table.begin() + slice.end;
        const auto it = std::lower_bound(first, last, key, [](const Range& r, std::uint32_t k) { return r.key < k; });
        return it != last && it->key == key ? &*it : nullptr;
    }

    // One event of a group: its chains advanced into the other buffer, new ones begun.
    template <bool Fuzzy, class Fire>
    [[gnu::always_inline]] void event(Group& grp, FeatureCode masked, std::int64_t start, Fire& fire) {
        std::vector<Chain>& next = grp.chains[1 - grp.current];
        next.clear();
        auto advance = [&](std::uint32_t element, std::int64_t chain_start) {
            const Element& el = elements_[element];
            if (el.flags & kLast) {
                if (rules_[el.rule].fires(chain_start, start))
                    fire(static_cast<int>(rule_pattern_[el.rule]),
                         Hit{0, static_cast<std::int32_t>(chain_start), 0, static_cast<std::int32_t>(start), 0.0});
                return;
            }
            next.push_back({element + 1, elements_[element + 1].value, el.waiting, chain_start});
        };
        // Chains under way: each extends if this is a vector it needs next, stays while an
        // adaptive fuzzy element's run goes on, or ends. (Two other layouts measured
        // slower: docs/design.md, "Measurements behind the code".)
        for (const Chain& c : grp.chains[grp.current]) {
            if (c.value == masked || (Fuzzy && (c.flags & kNextFuzzy) && allows(c.next, masked)))
                advance(c.next, c.start);
            else if (Fuzzy && (c.flags & kStays) && allows(c.next - 1, masked))
                next.push_back(c);
        }
        // Chains begun at the previous event, whose second element allows this vector.
        if (const Range* r = find(pairs_, grp.pairs, pair_key(grp.previous, masked)))
            for (std::uint32_t i = r->begin; i < r->end; ++i) {
                const PairStart& p = pair_starts_[i];
                // The first element's run: the previous segment, or for a fuzzy one that
                // absorbs runs, its run of events (first_runs_).
                const std::uint32_t second = p.second & ~kFuzzyFirst;
                const std::int64_t run =
                    Fuzzy && (p.second & kFuzzyFirst) ? first_runs_[first_run_of_[second]].start : grp.previous_start;
                advance(second, p.lead > 0 ? std::max(run, start - p.lead) : run);
            }
        // One-element patterns fire where a run of their vectors begins (every segment of
        // them when not run-absorbing).
        if (const Range* r = find(singles_, grp.singles, masked))
            for (std::uint32_t i = r->begin; i < r->end; ++i) {
                const std::uint32_t e = single_elements_[i];
                if (!Fuzzy || grp.every_segment || !(elements_[e].flags & kFuzzy) || !allows(e, grp.previous))
                    advance(e, start);
            }
        if constexpr (Fuzzy)
            for (std::uint32_t i = grp.first_runs.begin; i < grp.first_runs.end; ++i) {
                FirstRun& fr = first_runs_[i];
                const bool in = allows(fr.element, masked);
                if (in && !fr.in_run) fr.start = start;
                fr.in_run = in;
            }
    }

    std::vector<Group> groups_;
    int group_begin_[kSetCount + 1] = {};
    std::vector<Element> elements_;
    std::vector<Range> pairs_, singles_;  // per group, sorted by key
    std::vector<PairStart> pair_starts_;
    std::vector<std::uint32_t> single_elements_;                              // the elements of one-element patterns
    std::vector<FeatureCode> alternatives_;                                   // the fuzzy elements' further vectors
    std::vector<std::pair<std::uint32_t, std::uint32_t>> alternative_range_;  // per element, into alternatives_
    std::vector<std::int32_t> first_run_of_;               // per second element of a fuzzy-first pattern, its tracker
    std::vector<FirstRun> first_runs_;                     // per group, a Slice
    std::vector<SegmentFiringRule> rules_;                 // per pattern
    std::vector<std::uint32_t> rule_pattern_;              // per pattern its index among all patterns
    std::vector<std::uint32_t> rule_first_, rule_length_;  // per pattern its elements in elements_
};

}  // namespace kinedex
