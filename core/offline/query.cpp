#include "kinedex/core/offline/query.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <span>
#include <tuple>
#include <type_traits>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex {

bool QueryElement::allows(FeatureCode c) const {
    return std::binary_search(allowed.begin(), allowed.end(), c);
}

QueryElement element_from_mask(FeatureSet set, FeatureCode mask, FeatureCode value) {
    QueryElement e;
    const FeatureCode full = full_mask(set);
    mask &= full;
    for (unsigned v = 0; v <= full; ++v)
        if ((v & mask) == (value & mask)) e.allowed.push_back(static_cast<FeatureCode>(v));
    return e;
}

namespace {

std::vector<SegmentRef> united(const SetIndex& index, const QueryElement& e) {
    if (e.allowed.size() == 1) {
        auto l = index.list(e.allowed[0]);
        return {l.begin(), l.end()};
    }
    std::vector<SegmentRef> out;
    for (FeatureCode c : e.allowed) {
        auto l = index.list(c);
        out.insert(out.end(), l.begin(), l.end());
    }
    std::sort(out.begin(), out.end());  // each list is sorted and the lists are disjoint
    return out;
}

Hit make_hit(const SetIndex& index, SegmentRef first, SegmentRef last_start, SegmentRef last) {
    const Segment& a = index.segment_at(first);
    const Segment& f = index.segment_at(last_start);
    const Segment& b = index.segment_at(last);
    return {ref_motion(first), a.start, b.start + b.length, f.start, 0.0};
}

// Adaptive hits: the first run [first, first_end], the last run [last_start, last].
Hit make_adaptive_hit(const SetIndex& index, const Query& q, SegmentRef first, SegmentRef first_end,
                      SegmentRef last_start, SegmentRef last) {
    Hit h = make_hit(index, first, last_start, last);
    const Segment& fe = index.segment_at(first_end);
    if (q.lead_frames > 0 && q.elements.size() > 1) h.start = std::max(h.start, fe.start + fe.length - q.lead_frames);
    if (q.tail_frames > 0 && q.elements.size() > 1) h.end = std::min(h.end, h.fire + q.tail_frames);
    return h;
}

// Membership of every code of a set in each query element, for O(1) tests.
struct ElementBits {
    std::vector<std::vector<bool>> bits;
    ElementBits(const Query& q) {
        for (const auto& e : q.elements) {
            std::vector<bool> b(std::size_t{1} << kSetSize[static_cast<int>(q.set)], false);
            for (FeatureCode c : e.allowed) b[c] = true;
            bits.push_back(std::move(b));
        }
    }
    bool allows(std::size_t k, const Segment& s) const { return bits[k][s.code]; }
    bool allows(std::size_t k, FeatureCode c) const { return bits[k][c]; }
};

// The element whose united list is shortest (list sizes are offset differences).
std::size_t rarest_element(const SetIndex& index, const Query& q) {
    std::size_t best = 0, best_size = SIZE_MAX;
    for (std::size_t k = 0; k < q.elements.size(); ++k) {
        std::size_t n = 0;
        for (FeatureCode c : q.elements[k].allowed) n += index.list(c).size();
        if (n < best_size) best = k, best_size = n;
    }
    return best;
}

// The hit of the n segments of `motion` from `position` in the code table. Inlined by
// force, as the helpers below: they run once a candidate or a hit (docs/design.md).
[[gnu::always_inline]] inline void add_run_hit(const SetIndex& index, std::size_t n, std::uint32_t motion,
                                               std::size_t position, std::vector<Hit>& hits) {
    const std::int32_t* s = index.starts.data() + position;
    hits.push_back({motion, s[0], s[n], s[n - 1], 0.0});
}

// The query's codes, compared with the code table at a position: code by code (short
// queries: most candidates fail at the first code, cheaper than loading them all), or,
// Chunked, four codes at a time with no branch per code (long queries, where the place a
// candidate first differs is random and a per-code branch is mispredicted about once a
// candidate). Measurements: docs/design.md.
class WantedCodes {
public:
    explicit WantedCodes(std::span<const FeatureCode> want) : want_(want), chunks_((want.size() + 3) / 4) {
        chunked_ = want.size() > 12 && chunks_ <= value_.size();
        if (!chunked_) return;
        for (std::size_t j = 0; j < chunks_; ++j) {  // each chunk built in registers
            std::uint64_t v = 0, m = 0;
            for (std::size_t l = 0; l < 4 && 4 * j + l < want.size(); ++l) {
                v |= static_cast<std::uint64_t>(want[4 * j + l]) << (16 * l);
                m |= std::uint64_t{0xFFFF} << (16 * l);
            }
            value_[j] = v, mask_[j] = m;
        }
    }
    bool chunked() const { return chunked_; }
    // The codes at `at` are the query's (a kNoCode ends each motion, so a run never spans two).
    template <bool Chunked>
    [[gnu::always_inline]] bool match(const SetIndex& index, std::size_t at) const {
        const FeatureCode* c = index.codes.data() + at;
        if constexpr (Chunked)
            if (at + 4 * chunks_ <= index.codes.size()) {  // else near the table's end
                std::uint64_t diff = 0;
                for (std::size_t j = 0; j < chunks_; ++j) {
                    std::uint64_t v;
                    std::memcpy(&v, c + 4 * j, sizeof v);
                    diff |= (v ^ value_[j]) & mask_[j];
                }
                return diff == 0;
            }
        std::size_t k = 0;
        while (k < want_.size() && c[k] == want_[k]) ++k;
        return k == want_.size();
    }

private:
    std::span<const FeatureCode> want_;
    std::size_t chunks_;
    bool chunked_ = false;
    std::array<std::uint64_t, 16> value_, mask_;  // chunked only, and only the first chunks_
};

// Confirms candidates (list or pair-list entries) at element `anchor` of the query.
template <bool Chunked, class Entries>
[[gnu::always_inline]] inline void confirm_candidates(const SetIndex& index, const WantedCodes& wanted, std::size_t n,
                                                      Entries candidates, std::size_t anchor, std::vector<Hit>& hits) {
    const WantedCodes& want = wanted;
    for (const auto& e : candidates) {
        if constexpr (std::is_same_v<std::decay_t<decltype(e)>, SetIndex::PairEntry>) {
            // The position is at hand (no load of the motion's base); a run that would begin
            // in the motion before meets its closing kNoCode.
            if (e.position < anchor) continue;
            if (want.match<Chunked>(index, e.position - anchor))
                add_run_hit(index, n, e.motion, e.position - anchor, hits);
        } else {
            if (ref_segment(e) < anchor) continue;
            const std::size_t at = index.position(e) - anchor;
            if (want.match<Chunked>(index, at)) add_run_hit(index, n, ref_motion(e), at, hits);
        }
    }
}

// Exact hits, one feature vector per element: the intersection of the shifted lists
// L(v_k) - k, computed from the shortest list (or the shorter pair list, two consecutive
// codes, at that element): each entry at element k proposes m = ref - k, and the code table
// (which holds v_{m+n} directly) confirms or rejects it. O(|L_min| N) instead of
// O(sum |L(v_k)|).
void exact_hits(const SetIndex& index, std::span<const FeatureCode> want, std::vector<Hit>& hits) {
    const std::size_t n = want.size();
    std::size_t rare = 0, rare_size = SIZE_MAX;
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t size = index.list_begin[want[k] + 1] - index.list_begin[want[k]];
        if (size < rare_size) rare = k, rare_size = size;
    }
    // Room for the common case in one allocation, not a doubling series (a reserve of the
    // whole list would be a fresh mapping per query for the long ones).
    hits.reserve(256);  // no-op when reused
    const WantedCodes codes(want);
    auto confirm = [&](auto candidates, std::size_t anchor) {
        if (codes.chunked())
            confirm_candidates<true>(index, codes, n, candidates, anchor, hits);
        else
            confirm_candidates<false>(index, codes, n, candidates, anchor, hits);
    };
    const auto list = index.list(want[rare]);
    std::span<const SetIndex::PairEntry> after, before;
    if (rare + 1 < n) after = index.pair_list(want[rare], want[rare + 1]);
    if (rare > 0) before = index.pair_list(want[rare - 1], want[rare]);
    if (rare > 0 && before.size() < std::min(list.size(), rare + 1 < n ? after.size() : SIZE_MAX))
        confirm(before, rare - 1);
    else if (rare + 1 < n && after.size() < list.size())
        confirm(after, rare);
    else
        confirm(list, rare);
}

// Fuzzy hits, several vectors per element: the rarest element's united list proposes
// candidates, and each is confirmed element by element against the code table.
void fuzzy_hits(const SetIndex& index, const Query& q, std::vector<Hit>& hits) {
    const std::size_t n = q.elements.size(), rare = rarest_element(index, q);
    const ElementBits bits(q);
    for (SegmentRef r : united(index, q.elements[rare])) {
        if (ref_segment(r) < rare) continue;
        const std::size_t at = index.position(r) - rare;
        const FeatureCode* c = index.codes.data() + at;
        std::size_t k = 0;
        while (k < n && c[k] != SetIndex::kNoCode && bits.allows(k, c[k])) ++k;
        if (k == n) add_run_hit(index, n, ref_motion(r), at, hits);
    }
}

// One segment per element (exact, or fuzzy): exact_hits where every element allows one
// vector, which a fuzzy query may too.
void plain_hits(const SetIndex& index, const Query& q, std::vector<Hit>& hits) {
    const std::size_t n = q.elements.size();
    // The wanted codes on the stack for all but very long queries (no allocation per
    // query), gathered in one pass over the elements.
    std::array<FeatureCode, 64> short_want;
    std::vector<FeatureCode> long_want(n > short_want.size() ? n : 0);
    FeatureCode* want = n > short_want.size() ? long_want.data() : short_want.data();
    for (std::size_t k = 0; k < n; ++k) {
        const auto& allowed = q.elements[k].allowed;
        if (allowed.size() != 1) return fuzzy_hits(index, q, hits);
        want[k] = allowed[0];
    }
    exact_hits(index, {want, n}, hits);
}

// Adaptive hits (spec §7.3, run chaining): with consecutive elements disjoint, each
// element's run is forced, so from a maximal run of the rarest element the chain is found
// by walking the segment table back to the first element's run start and forward to the
// last element's run end.
void adaptive_hits(const SetIndex& index, const Query& q, std::vector<Hit>& hits) {
    const std::size_t n = q.elements.size(), rare = rarest_element(index, q);
    const ElementBits bits(q);
    const std::vector<SegmentRef> u = united(index, q.elements[rare]);
    for (std::size_t i = 0; i < u.size();) {
        // The maximal run [a, b] of the rarest element.
        std::size_t j = i;
        while (j + 1 < u.size() && u[j + 1] == u[j] + 1) ++j;
        const SegmentRef a = u[i], b = u[j];
        i = j + 1;
        const SegmentSequence& seq = index.segments[ref_motion(a)];
        std::int64_t lo = ref_segment(a), hi = ref_segment(b);
        std::int64_t first_end = hi, last_start = lo;
        bool ok = true;
        for (std::size_t k = rare; k-- > 0 && ok;) {  // backwards: elements rare-1 .. 0
            if (lo == 0 || !bits.allows(k, seq[lo - 1])) {
                ok = false;
                break;
            }
            const std::int64_t end = lo - 1;
            lo = end;
            while (lo > 0 && bits.allows(k, seq[lo - 1])) --lo;
            if (k == 0) first_end = end;
        }
        for (std::size_t k = rare + 1; k < n && ok; ++k) {  // forwards: elements rare+1 .. N
            if (hi + 1 >= static_cast<std::int64_t>(seq.size()) || !bits.allows(k, seq[hi + 1])) {
                ok = false;
                break;
            }
            last_start = hi + 1;
            hi = last_start;
            while (hi + 1 < static_cast<std::int64_t>(seq.size()) && bits.allows(k, seq[hi + 1])) ++hi;
        }
        if (!ok) continue;
        const std::uint32_t m = ref_motion(a);
        auto ref = [m](std::int64_t s) { return make_ref(m, static_cast<std::uint32_t>(s)); };
        hits.push_back(make_adaptive_hit(index, q, ref(lo), ref(first_end), ref(last_start), ref(hi)));
    }
    std::sort(hits.begin(), hits.end(),
              [](const Hit& x, const Hit& y) { return std::tie(x.motion, x.start) < std::tie(y.motion, y.start); });
}

bool disjoint(const QueryElement& x, const QueryElement& y) {
    std::size_t i = 0, j = 0;
    while (i < x.allowed.size() && j < y.allowed.size()) {
        if (x.allowed[i] == y.allowed[j]) return false;
        x.allowed[i] < y.allowed[j] ? ++i : ++j;
    }
    return true;
}

void check(const Query& q) {
    if (q.elements.empty()) throw Error("empty query");
    const FeatureCode full = full_mask(q.set);
    for (const auto& e : q.elements) {
        if (e.allowed.empty()) throw Error("query element allows no feature vector");
        if (e.allowed.back() > full)  // sorted: the last is the largest
            throw Error("query element allows a feature vector outside its set");
    }
    // Adaptive queries must be admissible (consecutive elements disjoint, spec §7.3), which
    // makes every element's run forced; queries made by masking an example always are.
    if (q.mode == QueryMode::adaptive)
        for (std::size_t k = 1; k < q.elements.size(); ++k)
            if (!disjoint(q.elements[k - 1], q.elements[k]))
                throw Error("adaptive query elements " + std::to_string(k - 1) + " and " + std::to_string(k) +
                            " overlap (not admissible)");
}

}  // namespace

void run_query(const SetIndex& index, const Query& q, std::vector<Hit>& hits) {
    check(q);
    hits.clear();
    if (q.mode == QueryMode::adaptive)
        adaptive_hits(index, q, hits);
    else
        plain_hits(index, q, hits);
}

std::vector<Hit> run_query(const SetIndex& index, const Query& q) {
    std::vector<Hit> hits;
    run_query(index, q, hits);
    return hits;
}

void scan_query(const SetIndex& index, const Query& q, std::vector<Hit>& hits) {
    check(q);
    hits.clear();
    const std::size_t n = q.elements.size();
    for (std::uint32_t m = 0; m < index.segments.size(); ++m) {
        const SegmentSequence& seq = index.segments[m];
        for (std::size_t s = 0; s < seq.size(); ++s) {
            if (q.mode != QueryMode::adaptive) {
                if (s + n > seq.size()) break;
                bool ok = true;
                for (std::size_t k = 0; k < n && ok; ++k) ok = q.elements[k].allows(seq[s + k].code);
                if (ok) hits.push_back(make_hit(index, make_ref(m, s), make_ref(m, s + n - 1), make_ref(m, s + n - 1)));
                continue;
            }
            // Adaptive: greedy maximal runs, starting where a run of the first element starts.
            if (!q.elements[0].allows(seq[s].code) || (s > 0 && q.elements[0].allows(seq[s - 1].code))) continue;
            std::size_t j = s, last_start = s, first_end = s;
            bool ok = true;
            for (std::size_t k = 0; k < n && ok; ++k) {
                if (j >= seq.size() || !q.elements[k].allows(seq[j].code)) {
                    ok = false;
                    break;
                }
                last_start = j;
                while (j < seq.size() && q.elements[k].allows(seq[j].code)) ++j;
                if (k == 0) first_end = j - 1;
            }
            if (ok)
                hits.push_back(make_adaptive_hit(index, q, make_ref(m, s), make_ref(m, first_end),
                                                 make_ref(m, last_start), make_ref(m, j - 1)));
        }
    }
}

std::vector<Hit> scan_query(const SetIndex& index, const Query& q) {
    std::vector<Hit> hits;
    scan_query(index, q, hits);
    return hits;
}

std::vector<Hit> merge_hits(const std::vector<std::vector<Hit>>& per_set) {
    if (per_set.empty()) return {};
    std::vector<Hit> acc = per_set[0];
    for (std::size_t k = 1; k < per_set.size(); ++k) {
        std::vector<Hit> next;
        const auto& other = per_set[k];
        std::size_t j0 = 0;
        for (const Hit& a : acc) {
            while (j0 < other.size() && other[j0].motion < a.motion) ++j0;
            for (std::size_t j = j0; j < other.size() && other[j].motion == a.motion; ++j) {
                const Hit& b = other[j];
                if (b.start >= a.end) break;
                if (b.end <= a.start) continue;
                next.push_back(
                    {a.motion, std::min(a.start, b.start), std::max(a.end, b.end), std::max(a.fire, b.fire), 0});
            }
        }
        std::sort(next.begin(), next.end(), [](const Hit& x, const Hit& y) {
            return std::tie(x.motion, x.start, x.end, x.fire) < std::tie(y.motion, y.start, y.end, y.fire);
        });
        next.erase(std::unique(next.begin(), next.end()), next.end());
        acc = std::move(next);
    }
    return acc;
}

}  // namespace kinedex
