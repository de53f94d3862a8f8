// The streaming MT-distance DTW (MtMatcher) against the whole matrix of spec §8.2 written
// out plainly: the same distance bit for bit and the same start at every column, on
// random templates (gray entries, one to forty columns) and random column sequences, with
// and without pruning.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <bit>
#include <limits>

#include "kinedex/core/runtime/mt_matcher.hpp"
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex::test {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Cell {
    float d = kInf;
    std::int64_t start = 0;
};

// Subsequence DTW, free start, steps (1,1), (1,2), (2,1) with weights 1, 1, 2, the cheapest
// predecessor chosen before the weight (ties: the first in that order); local cost the
// mismatches over the column's non-gray entries times one over all non-gray entries.
std::vector<Cell> reference_last_row(const MotionTemplate& p, const std::vector<PatternCode>& columns) {
    const int n = p.columns(), m = static_cast<int>(columns.size());
    std::vector<PatternCode> care(n), value(n);
    int total = 0;
    for (int i = 0; i < n; ++i) {
        for (int f = 0; f < feature_count(p.features); ++f) {
            if (p.quantized[i][f] != 2) care[i] |= PatternCode{1} << f;
            if (p.quantized[i][f] == 1) value[i] |= PatternCode{1} << f;
        }
        total += std::popcount(care[i]);
    }
    const float unit = total > 0 ? 1.0f / static_cast<float>(total) : 0.0f;
    std::vector<std::vector<Cell>> D(n, std::vector<Cell>(m));
    auto at = [&](int i, int j) { return i >= 0 && j >= 0 ? D[i][j] : Cell{}; };
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < n; ++i) {
            const float cost = static_cast<float>(std::popcount((columns[j] ^ value[i]) & care[i])) * unit;
            if (i == 0) {
                D[i][j] = {cost, j};
                continue;
            }
            const Cell steps[3] = {at(i - 1, j - 1), at(i - 1, j - 2), at(i - 2, j - 1)};
            const float weight[3] = {1, 1, 2};
            int k = 0;
            for (int s = 1; s < 3; ++s)
                if (steps[s].d < steps[k].d) k = s;
            if (steps[k].d == kInf) continue;
            D[i][j] = {steps[k].d + weight[k] * cost, steps[k].start};
        }
    return D[n - 1];
}

RC_GTEST_PROP(MtMatcher, EqualsTheWholeDtwMatrix, ()) {
    const int n = *rc::gen::inRange(1, 41), m = *rc::gen::inRange(1, 120), features = 31;
    const int alphabet = *rc::gen::inRange(1, 5);  // few distinct columns: ties and exact matches
    std::vector<PatternCode> letters;
    for (int a = 0; a < alphabet; ++a) letters.push_back(*rc::gen::inRange<PatternCode>(0, PatternCode{1} << features));
    MotionTemplate p;
    p.quantized.resize(n);
    p.mt.resize(n);
    for (int i = 0; i < n; ++i) {
        const PatternCode c = letters[*rc::gen::inRange(0, alphabet)];
        for (int f = 0; f < features; ++f)
            p.quantized[i][f] = *rc::gen::inRange(0, 6) == 0 ? 2 : static_cast<std::uint8_t>((c >> f) & 1);
    }
    std::vector<PatternCode> columns;
    for (int j = 0; j < m; ++j) {
        PatternCode c = letters[*rc::gen::inRange(0, alphabet)];
        if (*rc::gen::inRange(0, 4) == 0) c ^= PatternCode{1} << *rc::gen::inRange(0, features);
        columns.push_back(c);
    }
    const std::vector<Cell> want = reference_last_row(p, columns);
    const float limit = *rc::gen::element(kInf, 0.05f, 0.2f);
    MtMatcher matcher(p, limit);
    for (int j = 0; j < m; ++j) {
        std::int64_t start = -1;
        const float d = matcher.push(columns[j], start);
        if (want[j].d <= limit) {
            RC_ASSERT(d == want[j].d);
            RC_ASSERT(start == want[j].start);
        } else {
            RC_ASSERT(!(d <= limit));
        }
    }
}

}  // namespace
}  // namespace kinedex::test
