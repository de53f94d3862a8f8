#include "kinedex/core/offline/column_choice.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <limits>

#include "kinedex/core/runtime/mt_matcher.hpp"

namespace kinedex {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// A template row as the matcher reads it: the required values and which entries are required.
struct Row {
    PatternCode value = 0, care = 0;
};

std::vector<Row> rows_of(const MotionTemplate& t) {
    std::vector<Row> rows(t.quantized.size());
    for (std::size_t i = 0; i < rows.size(); ++i)
        for (int f = 0; f < feature_count(t.features); ++f) {
            if (t.quantized[i][f] != kGrayQuantized) rows[i].care |= PatternCode{1} << f;
            if (t.quantized[i][f] == 1) rows[i].value |= PatternCode{1} << f;
        }
    return rows;
}

// How a subset's approximate distances sort the clips: wrong at the F1-best cut, then how
// many more of its entries a performer never seen may break and still be found (larger is
// better): half the gap between the nearest negative beyond the cut and the farthest example
// within it, in entries of the template from every example, less the entries of the subset
// an example left out with its performer breaks on average (what the next performer is
// expected to break anyway). A feature the examples agree on and the negatives too changes
// neither, and is kept: only what costs is dropped.
struct Score {
    long wrong = 0;
    double tolerance = 0;
    bool better_than(const Score& o) const {
        return wrong != o.wrong ? wrong < o.wrong : tolerance > o.tolerance + 1e-4 * std::abs(o.tolerance) + 1e-6;
    }
};

Score score_of(const ColumnEvidence& e, PatternCode subset) {
    std::vector<float> pos, neg;
    for (const FeatureMismatches& m : e.examples) pos.push_back(subset_distance(m, subset));
    for (const FeatureMismatches& m : e.negatives) neg.push_back(subset_distance(m, subset));
    const float tau = choose_threshold(pos, neg);
    Score s;
    float farthest_in = 0, nearest_out = kInf;
    for (float d : pos) {
        if (d <= tau)
            farthest_in = std::max(farthest_in, d);
        else
            ++s.wrong;
    }
    for (float d : neg) {
        if (d <= tau)
            ++s.wrong;
        else
            nearest_out = std::min(nearest_out, d);
    }
    if (nearest_out == kInf) nearest_out = tau;  // no negative beyond the cut: the cut's own
    double entries = 0;
    for (int f = 0; f < kMaxPatternFeatures; ++f)
        if (subset >> f & 1) entries += e.negatives.empty() ? 0 : e.negatives.front().entries[f];
    double expected = 0;  // the breaks of an average example, in the subset's entries
    for (const FeatureMismatches& m : e.examples)
        if (m.distance != kInf)
            for (int f = 0; f < kMaxPatternFeatures; ++f)
                if (subset >> f & 1) expected += m.mismatches[f] / static_cast<double>(e.examples.size());
    s.tolerance = entries * 0.5 * (nearest_out - farthest_in) - expected;
    return s;
}

}  // namespace

FeatureMismatches mismatches_along_match(const MotionTemplate& t, std::span<const PatternCode> columns) {
    FeatureMismatches out;
    const int features = feature_count(t.features);
    for (const auto& row : t.quantized)
        for (int f = 0; f < features; ++f) out.entries[f] += row[f] != 2;
    const std::vector<Row> rows = rows_of(t);
    const std::size_t n = rows.size(), m = columns.size();
    out.distance = kInf;
    if (n == 0 || m == 0) return out;
    const float unit = mismatch_cost(t);
    const int w_max = t.max_warp;
    // D and the step taken into each cell: 0 a start at row 0, 1 (1,1), 2k-2 (1,k), 2k-1 (k,1).
    std::vector<float> d(n * m, kInf);
    std::vector<std::uint8_t> step(n * m, 0);
    auto at = [&](std::size_t i, std::size_t j) { return i * m + j; };
    auto cost = [&](std::size_t i, std::size_t j) {
        return static_cast<float>(std::popcount((columns[j] ^ rows[i].value) & rows[i].care)) * unit;
    };
    for (std::size_t j = 0; j < m; ++j) {
        d[at(0, j)] = cost(0, j);
        for (std::size_t i = 1; i < n; ++i) {
            float best = kInf, w = 1;
            std::uint8_t s = 0;
            auto consider = [&](std::size_t pi, std::size_t pj, float weight, std::uint8_t code) {
                if (d[at(pi, pj)] < best) best = d[at(pi, pj)], w = weight, s = code;
            };
            if (j >= 1) consider(i - 1, j - 1, 1, 1);
            for (int k = 2; k <= w_max; ++k) {
                const auto uk = static_cast<std::size_t>(k);
                if (j >= uk) consider(i - 1, j - uk, 1, static_cast<std::uint8_t>(2 * k - 2));
                if (j >= 1 && i >= uk)
                    consider(i - uk, j - 1, static_cast<float>(k), static_cast<std::uint8_t>(2 * k - 1));
            }
            if (best == kInf) continue;
            d[at(i, j)] = best + w * cost(i, j);
            step[at(i, j)] = s;
        }
    }
    std::size_t end = 0;
    for (std::size_t j = 0; j < m; ++j)
        if (d[at(n - 1, j)] < d[at(n - 1, end)]) end = j;
    if (d[at(n - 1, end)] == kInf) return out;
    out.distance = d[at(n - 1, end)];
    std::size_t i = n - 1, j = end;
    while (true) {
        const std::uint8_t s = step[at(i, j)];
        const int k = s <= 1 ? 1 : (s + 2) / 2;
        const float w = s >= 3 && s % 2 == 1 ? static_cast<float>(k) : 1.0f;
        const PatternCode wrong = (columns[j] ^ rows[i].value) & rows[i].care;
        for (int f = 0; f < features; ++f)
            if (wrong >> f & 1) out.mismatches[f] += w;
        if (s == 0) break;
        if (s == 1)
            --i, --j;
        else if (s % 2 == 0)
            --i, j -= static_cast<std::size_t>(k);
        else
            i -= static_cast<std::size_t>(k), --j;
    }
    return out;
}

float subset_distance(const FeatureMismatches& m, PatternCode subset) {
    if (m.distance == kInf) return kInf;
    float wrong = 0, entries = 0;
    for (int f = 0; f < kMaxPatternFeatures; ++f)
        if (subset >> f & 1) wrong += m.mismatches[f], entries += m.entries[f];
    return entries > 0 ? wrong / entries : 0.0f;
}

PatternCode choose_columns(const ColumnEvidence& e) {
    PatternCode chosen = 0;  // features the template from every example specifies somewhere
    for (const FeatureMismatches& m : e.negatives)
        for (int f = 0; f < feature_count(e.features); ++f)
            if (m.entries[f] > 0) chosen |= PatternCode{1} << f;
    Score current = score_of(e, chosen);
    while (std::popcount(chosen) > 1) {
        PatternCode drop = 0;
        Score best = current;
        for (int f = 0; f < feature_count(e.features); ++f) {
            const PatternCode bit = PatternCode{1} << f;
            if (!(chosen & bit)) continue;
            const Score s = score_of(e, chosen & ~bit);
            if (s.better_than(best)) best = s, drop = bit;
        }
        if (!drop) break;
        chosen &= ~drop, current = best;
    }
    return chosen;
}

MotionTemplate subset_template(std::vector<TemplateColumn> columns, PatternFeatures features, PatternCode subset,
                               float gray_delta, int max_warp) {
    for (auto& column : columns)
        for (int f = 0; f < feature_count(features); ++f)
            if (!(subset >> f & 1)) column[f] = 0.5f;  // gray at any gray_delta
    return finished_template(std::move(columns), features, std::nullopt, gray_delta, max_warp);
}

}  // namespace kinedex
