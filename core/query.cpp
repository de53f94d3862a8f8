#include "core/query.hpp"

#include <algorithm>
#include <stdexcept>
#include <tuple>

namespace kinedex {

bool QueryElement::allows(FeatureCode c) const { return std::binary_search(allowed.begin(), allowed.end(), c); }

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

// R = (R + 1) ∩ L, in place.
void shift_intersect(std::vector<SegmentRef>& r, std::span<const SegmentRef> l) {
    std::size_t out = 0, j = 0;
    for (std::size_t i = 0; i < r.size() && j < l.size(); ++i) {
        const SegmentRef want = r[i] + 1;
        while (j < l.size() && l[j] < want) ++j;
        if (j < l.size() && l[j] == want) r[out++] = want;
    }
    r.resize(out);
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

// Exact queries: the shortest list L(w_k) gives the candidates m = ref - k; each is checked
// against the segment table, which holds v_{m+n} directly. Equal to intersecting all the
// shifted lists, at O(|L_min| N) instead of O(sum |L(w_n)|).
std::vector<Hit> exact(const SetIndex& index, const Query& q) {
    const std::size_t n = q.elements.size();
    std::size_t rare = 0;
    for (std::size_t k = 1; k < n; ++k)
        if (index.list(q.elements[k].allowed[0]).size() < index.list(q.elements[rare].allowed[0]).size()) rare = k;
    std::vector<Hit> hits;
    for (SegmentRef r : index.list(q.elements[rare].allowed[0])) {
        if (ref_segment(r) < rare) continue;
        const SegmentRef first = r - rare;
        const SegmentSequence& seq = index.segments[ref_motion(r)];
        if (ref_segment(first) + n > seq.size()) continue;
        bool ok = true;
        for (std::size_t k = 0; k < n && ok; ++k) ok = seq[ref_segment(first) + k].code == q.elements[k].allowed[0];
        if (ok) hits.push_back(make_hit(index, first, first + (n - 1), first + (n - 1)));
    }
    return hits;
}

std::vector<Hit> exact_or_fuzzy(const SetIndex& index, const Query& q) {
    const std::size_t n = q.elements.size();
    bool single = true;
    for (const auto& e : q.elements) single = single && e.allowed.size() == 1;
    if (single) return exact(index, q);
    std::vector<SegmentRef> r = united(index, q.elements[0]);
    for (std::size_t k = 1; k < n && !r.empty(); ++k) {
        if (q.elements[k].allowed.size() == 1) shift_intersect(r, index.list(q.elements[k].allowed[0]));
        else {
            auto u = united(index, q.elements[k]);
            shift_intersect(r, u);
        }
    }
    std::vector<Hit> hits;
    hits.reserve(r.size());
    for (SegmentRef last : r) hits.push_back(make_hit(index, last - (n - 1), last, last));
    return hits;
}

struct Run {
    SegmentRef a, b;  // first and last segment of a maximal run
};

std::vector<Run> runs_of(const std::vector<SegmentRef>& u) {
    std::vector<Run> runs;
    for (std::size_t i = 0; i < u.size();) {
        std::size_t j = i;
        while (j + 1 < u.size() && u[j + 1] == u[j] + 1 && ref_motion(u[j + 1]) == ref_motion(u[i])) ++j;
        runs.push_back({u[i], u[j]});
        i = j + 1;
    }
    return runs;
}

std::vector<Hit> adaptive(const SetIndex& index, const Query& q) {
    struct Chain {
        SegmentRef start, first_end, last_start, end;
    };
    std::vector<Chain> chains;
    for (const Run& r : runs_of(united(index, q.elements[0]))) chains.push_back({r.a, r.b, r.a, r.b});
    for (std::size_t k = 1; k < q.elements.size() && !chains.empty(); ++k) {
        std::vector<Run> runs = runs_of(united(index, q.elements[k]));
        std::size_t out = 0, j = 0;
        // Chains and runs are both sorted and disjoint: a two-pointer merge on a' == b + 1.
        for (std::size_t i = 0; i < chains.size() && j < runs.size(); ++i) {
            const SegmentRef want = chains[i].end + 1;
            while (j < runs.size() && runs[j].a < want) ++j;
            if (j < runs.size() && runs[j].a == want)
                chains[out++] = {chains[i].start, chains[i].first_end, runs[j].a, runs[j].b};
        }
        chains.resize(out);
    }
    std::vector<Hit> hits;
    hits.reserve(chains.size());
    for (const Chain& c : chains)
        hits.push_back(make_adaptive_hit(index, q, c.start, c.first_end, c.last_start, c.end));
    return hits;
}

void check(const Query& q) {
    if (q.elements.empty()) throw std::invalid_argument("empty query");
    for (const auto& e : q.elements)
        if (e.allowed.empty()) throw std::invalid_argument("query element allows no feature vector");
}

}  // namespace

std::vector<Hit> run_query(const SetIndex& index, const Query& q) {
    check(q);
    return q.mode == QueryMode::adaptive ? adaptive(index, q) : exact_or_fuzzy(index, q);
}

std::vector<Hit> scan_query(const SetIndex& index, const Query& q) {
    check(q);
    std::vector<Hit> hits;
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
                hits.push_back(make_adaptive_hit(index, q, make_ref(m, s), make_ref(m, first_end), make_ref(m, last_start),
                                                 make_ref(m, j - 1)));
        }
    }
    return hits;
}

Query query_from_example(std::span<const FrameCodes> clip, FeatureSet set, FeatureCode mask, QueryMode mode) {
    mask &= full_mask(set);
    if (mode == QueryMode::exact && mask != full_mask(set))
        throw std::invalid_argument("exact queries use every feature of the set; use fuzzy or adaptive for a subset");
    Query q;
    q.set = set;
    q.mode = mode;
    SegmentSequence segs = segment(clip, set, mask);
    for (const Segment& s : segs) q.elements.push_back(element_from_mask(set, mask, s.code));
    if (mode == QueryMode::adaptive && !segs.empty()) {
        q.lead_frames = 2 * segs.front().length;
        q.tail_frames = 2 * segs.back().length;
    }
    return q;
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
                next.push_back({a.motion, std::min(a.start, b.start), std::max(a.end, b.end), std::max(a.fire, b.fire), 0});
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
