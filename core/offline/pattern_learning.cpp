#include "kinedex/core/offline/pattern_learning.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <limits>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/threshold_cuts.hpp"

namespace kinedex {

namespace {

constexpr float kInfiniteCost = std::numeric_limits<float>::infinity();
using Column = TemplateColumn;
using Sequence = std::vector<PatternCode>;

// Features past a set's count are 0 in every code and column, so they never cost.
Column to_column(PatternCode code) {
    Column c{};
    for (int f = 0; f < kMaxPatternFeatures; ++f) c[f] = static_cast<float>((code >> f) & 1);
    return c;
}

float column_cost(const Column& t, PatternCode code, int features) {
    float s = 0;
    for (int f = 0; f < features; ++f) s += std::abs(t[f] - static_cast<float>((code >> f) & 1));
    return s / static_cast<float>(features);
}

// Classic DTW (steps (1,0), (0,1), (1,1)) of an example against a real-valued template;
// returns, per template column, the example columns matched to it, and the total cost.
float align(const std::vector<Column>& t, const Sequence& e, int features, std::vector<std::vector<int>>& matched) {
    const std::size_t n = t.size(), m = e.size();
    std::vector<float> d(n * m);
    auto at = [&](std::size_t i, std::size_t j) -> float& { return d[i * m + j]; };
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < m; ++j) {
            const float c = column_cost(t[i], e[j], features);
            float best = i == 0 && j == 0 ? 0 : kInfiniteCost;
            if (i > 0) best = std::min(best, at(i - 1, j));
            if (j > 0) best = std::min(best, at(i, j - 1));
            if (i > 0 && j > 0) best = std::min(best, at(i - 1, j - 1));
            at(i, j) = best + c;
        }
    matched.assign(n, {});
    std::size_t i = n - 1, j = m - 1;
    while (true) {
        matched[i].push_back(static_cast<int>(j));
        if (i == 0 && j == 0) break;
        if (i == 0)
            --j;
        else if (j == 0)
            --i;
        else {
            const float a = at(i - 1, j - 1), b = at(i - 1, j), c = at(i, j - 1);
            if (a <= b && a <= c)
                --i, --j;
            else if (b <= c)
                --i;
            else
                --j;
        }
    }
    return at(n - 1, m - 1) / static_cast<float>(n + m);
}

// Classic DTW cost of one example against another, as `align` computes it with the first
// as the template (a binary column costs the features that differ, a popcount), per step.
float example_cost(const Sequence& a, const Sequence& b, int features) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<float> prev(m), row(m);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < m; ++j) {
            const float c = static_cast<float>(std::popcount(a[i] ^ b[j])) / static_cast<float>(features);
            float best = i == 0 && j == 0 ? 0 : kInfiniteCost;
            if (i > 0) best = std::min(best, prev[j]);
            if (j > 0) best = std::min(best, row[j - 1]);
            if (i > 0 && j > 0) best = std::min(best, prev[j - 1]);
            row[j] = best + c;
        }
        std::swap(prev, row);
    }
    return prev[m - 1] / static_cast<float>(n + m);
}

std::vector<Column> average_template(const std::vector<Sequence>& examples, int features, int iterations) {
    // Start from the medoid: the example closest (DTW) to all others.
    std::size_t medoid = 0;
    float best = kInfiniteCost;
    std::vector<std::vector<int>> matched;
    for (std::size_t a = 0; a < examples.size(); ++a) {
        float total = 0;
        for (std::size_t b = 0; b < examples.size(); ++b)
            if (b != a) total += example_cost(examples[a], examples[b], features);
        if (total < best) best = total, medoid = a;
    }
    std::vector<Column> t;
    for (auto c : examples[medoid]) t.push_back(to_column(c));
    // Align every example to the template and average what lands on each column.
    for (int it = 0; it < iterations; ++it) {
        std::vector<Column> sum(t.size(), Column{});
        for (const auto& e : examples) {
            align(t, e, features, matched);
            for (std::size_t i = 0; i < t.size(); ++i) {
                Column avg{};
                for (int j : matched[i])
                    for (int f = 0; f < features; ++f) avg[f] += static_cast<float>((e[j] >> f) & 1);
                for (int f = 0; f < features; ++f) sum[i][f] += avg[f] / static_cast<float>(matched[i].size());
            }
        }
        for (std::size_t i = 0; i < t.size(); ++i)
            for (int f = 0; f < features; ++f) t[i][f] = sum[i][f] / static_cast<float>(examples.size());
    }
    return t;
}

// Drops the steady lead-in and lead-out (columns whose quantized form repeats at the ends,
// keeping two): examples are cut with idle margins of varying length, and a template that
// insists on long margins cannot match a tightly cut or a live occurrence.
void trim_steady_ends(MotionTemplate& p) {
    auto same = [&](std::size_t a, std::size_t b) { return p.quantized[a] == p.quantized[b]; };
    std::size_t lo = 0, hi = p.mt.size();
    while (hi - lo > 4 && same(lo, lo + 2)) ++lo;
    while (hi - lo > 4 && same(hi - 1, hi - 3)) --hi;
    p.mt = std::vector<Column>(p.mt.begin() + static_cast<long>(lo), p.mt.begin() + static_cast<long>(hi));
    p.quantized = {p.quantized.begin() + static_cast<long>(lo), p.quantized.begin() + static_cast<long>(hi)};
}

MotionTemplate template_of(const std::vector<Sequence>& examples, const LearnOptions& o, int max_warp) {
    return finished_template(averaged_columns(examples, o.features, o.iterations), o.features, o.region, o.gray_delta,
                             max_warp);
}

}  // namespace

std::vector<TemplateColumn> averaged_columns(const std::vector<std::vector<PatternCode>>& examples,
                                             PatternFeatures features, int iterations) {
    assert(!examples.empty());
    return average_template(examples, feature_count(features), iterations);
}

MotionTemplate finished_template(std::vector<TemplateColumn> columns, PatternFeatures features,
                                 std::optional<FeatureSet> region, float gray_delta, int max_warp) {
    assert(max_warp >= kSpecTemplateWarp && max_warp <= kMaxTemplateWarp);
    MotionTemplate p;
    p.features = features;
    p.max_warp = max_warp;
    p.mt = std::move(columns);
    if (region) {
        const PatternCode kept = region_mask(features, *region);
        for (auto& column : p.mt)
            for (int f = 0; f < feature_count(features); ++f)
                if (!(kept >> f & 1)) column[f] = 0.5f;  // gray at any gray_delta
    }
    quantize(p, gray_delta);
    trim_steady_ends(p);
    return p;
}

int learned_template_warp(bool with_negatives) {
    return with_negatives ? kWarpWithNegatives : kSpecTemplateWarp;
}

PatternFeatures default_template_features(bool with_negatives) {
    return with_negatives ? PatternFeatures::relational31 : PatternFeatures::templates39;
}

std::optional<PatternFeatures> learn_features_named(std::string_view name, bool with_negatives) {
    return name == "auto" ? default_template_features(with_negatives) : parse_pattern_features(name);
}

float choose_threshold(std::vector<float> pos, std::vector<float> neg) {
    const std::vector<float> cuts = distinct_cuts(pos, neg);
    if (cuts.empty()) {  // no finite distance: cut at 0.1 when none is given, else beyond them all
        const std::array<float, 1> only{pos.empty() && neg.empty() ? 0.1f : std::numeric_limits<float>::infinity()};
        return halfway_past(only, 0);
    }
    std::size_t best = 0;
    double best_f1 = -1;
    for (std::size_t i = 0; i < cuts.size(); ++i) {
        const float tau = cuts[i];
        const auto tp = std::count_if(pos.begin(), pos.end(), [&](float d) { return d <= tau; });
        const auto fp = std::count_if(neg.begin(), neg.end(), [&](float d) { return d <= tau; });
        const auto fn = static_cast<long>(pos.size()) - tp;
        const double f1 = 2.0 * tp / std::max(1.0, 2.0 * tp + fp + fn);
        if (f1 > best_f1 + 1e-12) best_f1 = f1, best = i;
    }
    return halfway_past(cuts, best);
}

Pattern learn_pattern(const std::string& name, const std::vector<std::vector<PatternCode>>& examples,
                      const std::vector<std::vector<PatternCode>>& negatives, const LearnOptions& o) {
    std::vector<Sequence> usable;
    for (const auto& e : examples)
        if (!e.empty()) usable.push_back(e);
    if (usable.empty()) throw InputError("learn: no example with frames");
    const bool with_negatives =
        std::any_of(negatives.begin(), negatives.end(), [](const auto& n) { return !n.empty(); });
    const int warp = learned_template_warp(with_negatives);
    MotionTemplate p = template_of(usable, o, warp);
    // Leave-one-out distances: how far an unseen example of the action lies from the rest.
    for (std::size_t k = 0; k < usable.size() && usable.size() > 1; ++k) {
        std::vector<Sequence> rest;
        for (std::size_t i = 0; i < usable.size(); ++i)
            if (i != k) rest.push_back(usable[i]);
        p.example_distances.push_back(min_distance(template_of(rest, o, warp), usable[k]));
    }
    if (usable.size() == 1) p.example_distances.push_back(min_distance(p, usable[0]));
    std::vector<float> neg;
    for (const auto& n : negatives)
        if (!n.empty()) neg.push_back(min_distance(p, n));
    p.threshold = choose_threshold(p.example_distances, neg);
    if (neg.empty()) p.threshold = std::clamp(p.threshold, kExamplesOnlyThresholds.lo, kExamplesOnlyThresholds.hi);
    double lo = 1e9, hi = 0;
    for (const auto& e : usable) {
        lo = std::min(lo, e.size() / kTemplateRate);
        hi = std::max(hi, e.size() / kTemplateRate);
    }
    p.min_seconds = lo;
    p.max_seconds = hi;
    return Pattern{name, std::move(p), {}, false};
}

}  // namespace kinedex
