#include "kinedex/core/offline/dtw_classifier.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>

namespace kinedex {
namespace {

// Euclidean distance of two frames (four partial sums, so the loop pipelines).
double frame_distance(const double* a, const double* b, std::size_t dims) {
    double s[4] = {0, 0, 0, 0};
    std::size_t k = 0;
    for (; k + 4 <= dims; k += 4)
        for (std::size_t l = 0; l < 4; ++l) {
            const double d = a[k + l] - b[k + l];
            s[l] += d * d;
        }
    for (; k < dims; ++k) {
        const double d = a[k] - b[k];
        s[0] += d * d;
    }
    return std::sqrt((s[0] + s[1]) + (s[2] + s[3]));
}

enum class Step { up, left, diagonal };  // to a's previous frame, to b's, to both

// The way back from a cell, given D of the cell above (a's previous frame), to the left
// and diagonally: the smallest, ties to the diagonal, then to `preferred` of up and left.
// GRT prefers up; on the transposed matrix (b against a) its up is our left.
template <Step preferred>
Step step_back(double up, double left, double diagonal) {
    double best = preferred == Step::up ? up : left;
    Step step = preferred;
    if (const double other = preferred == Step::up ? left : up; other < best)
        best = other, step = preferred == Step::up ? Step::left : Step::up;
    return diagonal <= best ? Step::diagonal : step;
}

// D row by row over a's frames, and along each way back (way 0: a against b, way 1: b
// against a) the sum of D over the path to each cell and its length; each way's mean into
// out[way].
template <int ways>
void accumulate(const TimeSeries& a, const TimeSeries& b, DtwRows& rows, double* out) {
    const std::size_t m = a.frames(), n = b.frames(), dims = a.dims;
    assert(m > 0 && n > 0 && a.dims == b.dims);
    for (int r = 0; r < 2; ++r) {
        rows.cost[r].resize(n);
        for (int w = 0; w < ways; ++w) rows.path_sum[w][r].resize(n), rows.path_length[w][r].resize(n);
    }
    for (std::size_t i = 0; i < m; ++i) {
        const int cur = static_cast<int>(i & 1), prev = cur ^ 1;
        double* d = rows.cost[cur].data();
        const double* d_prev = rows.cost[prev].data();
        for (std::size_t j = 0; j < n; ++j) {
            const double c = frame_distance(a.frame(i), b.frame(j), dims);
            if (i == 0 && j == 0) {
                d[0] = c;
                for (int w = 0; w < ways; ++w) rows.path_sum[w][cur][0] = c, rows.path_length[w][cur][0] = 1;
                continue;
            }
            const double up = i > 0 ? d_prev[j] : 0, left = j > 0 ? d[j - 1] : 0;
            const double diagonal = i > 0 && j > 0 ? d_prev[j - 1] : 0;
            d[j] = c + (i == 0 ? left : j == 0 ? up : std::min({up, left, diagonal}));
            for (int w = 0; w < ways; ++w) {
                Step step = i == 0 ? Step::left : Step::up;
                if (i > 0 && j > 0)
                    step = w == 0 ? step_back<Step::up>(up, left, diagonal) : step_back<Step::left>(up, left, diagonal);
                const int row = step == Step::left ? cur : prev;
                const std::size_t col = step == Step::up ? j : j - 1;
                rows.path_sum[w][cur][j] = d[j] + rows.path_sum[w][row][col];
                rows.path_length[w][cur][j] = rows.path_length[w][row][col] + 1;
            }
        }
    }
    const int last = static_cast<int>((m - 1) & 1);
    for (int w = 0; w < ways; ++w)
        out[w] = rows.path_sum[w][last][n - 1] / static_cast<double>(rows.path_length[w][last][n - 1]);
}

}  // namespace

double dtw_distance(const TimeSeries& a, const TimeSeries& b, DtwRows& rows) {
    double out[1];
    accumulate<1>(a, b, rows, out);
    return out[0];
}

double dtw_distance(const TimeSeries& a, const TimeSeries& b) {
    DtwRows rows;
    return dtw_distance(a, b, rows);
}

std::pair<double, double> dtw_distances_both_ways(const TimeSeries& a, const TimeSeries& b, DtwRows& rows) {
    double out[2];
    accumulate<2>(a, b, rows, out);
    return {out[0], out[1]};
}

DtwTrainingDistances::DtwTrainingDistances(std::span<const DtwExample* const> examples, const RunJobs& run_jobs) {
    // Each job fills its own slots: the map is built before and only read after.
    std::vector<std::vector<std::pair<const DtwExample*, std::pair<double, double>>>> rows(examples.size());
    std::vector<std::function<void()>> jobs;
    for (std::size_t x = 0; x < examples.size(); ++x)
        jobs.push_back([&, x] {
            DtwRows dtw_rows;
            for (std::size_t y = x + 1; y < examples.size(); ++y)
                if (examples[y]->label == examples[x]->label)
                    rows[x].push_back(
                        {examples[y], dtw_distances_both_ways(examples[x]->series, examples[y]->series, dtw_rows)});
        });
    if (run_jobs)
        run_jobs(jobs);
    else
        for (const auto& job : jobs) job();
    for (std::size_t x = 0; x < examples.size(); ++x)
        for (const auto& [y, d] : rows[x]) {
            distances_[{examples[x], y}] = d.first;
            distances_[{y, examples[x]}] = d.second;
        }
}

double DtwTrainingDistances::operator()(const DtwExample* a, const DtwExample* b) const {
    const auto it = distances_.find({a, b});
    assert(it != distances_.end());
    return it->second;
}

DtwClassifier::DtwClassifier(std::span<const DtwExample* const> examples, DtwOptions options,
                             const DtwTrainingDistances* known)
    : options_(options) {
    assert(!examples.empty());
    std::vector<std::vector<const DtwExample*>> members;
    for (const DtwExample* e : examples) {
        assert(e->series.dims == examples[0]->series.dims && e->series.frames() > 0);
        const auto k =
            static_cast<std::size_t>(std::find_if(templates_.begin(), templates_.end(),
                                                  [&](const DtwTemplate& t) { return t.label == e->label; }) -
                                     templates_.begin());
        if (k == templates_.size()) templates_.push_back({e->label, {}, 0, 0, 0, 0}), members.emplace_back();
        members[k].push_back(e);
    }
    DtwRows rows;
    for (std::size_t k = 0; k < templates_.size(); ++k) {
        const std::vector<const DtwExample*>& s = members[k];
        const std::size_t n = s.size();
        std::vector<double> dist(n * n, 0);  // dist[x * n + y]: x as the template
        for (std::size_t x = 0; x < n; ++x)
            for (std::size_t y = x + 1; y < n; ++y)
                if (known)
                    dist[x * n + y] = (*known)(s[x], s[y]), dist[y * n + x] = (*known)(s[y], s[x]);
                else
                    std::tie(dist[x * n + y], dist[y * n + x]) =
                        dtw_distances_both_ways(s[x]->series, s[y]->series, rows);
        // The example closest on average to the others (the first of equals).
        std::size_t best = 0;
        double best_mean = 0;
        for (std::size_t x = 0; x < n && n > 1; ++x) {
            double total = 0;
            for (std::size_t y = 0; y < n; ++y) total += dist[x * n + y];
            if (const double mean = total / static_cast<double>(n - 1); x == 0 || mean < best_mean)
                best = x, best_mean = mean;
        }
        DtwTemplate& t = templates_[k];
        t.series = s[best]->series;
        t.example = best;
        if (n > 2) {
            t.mean = best_mean;
            double sq = 0;
            for (std::size_t y = 0; y < n; ++y)
                if (y != best) sq += (dist[best * n + y] - best_mean) * (dist[best * n + y] - best_mean);
            t.sigma = std::sqrt(sq / static_cast<double>(n - 2));
        }
    }
    set_null_rejection_coefficient(options_.null_rejection_coefficient);
}

void DtwClassifier::set_null_rejection_coefficient(double coefficient) {
    options_.null_rejection_coefficient = coefficient;
    for (DtwTemplate& t : templates_) t.threshold = t.mean + coefficient * t.sigma;
}

std::vector<double> DtwClassifier::distances(const TimeSeries& s) const {
    DtwRows rows;
    std::vector<double> out;
    out.reserve(templates_.size());
    for (const DtwTemplate& t : templates_) out.push_back(dtw_distance(t.series, s, rows));
    return out;
}

std::optional<std::size_t> DtwClassifier::decide(std::span<const double> distances) const {
    assert(distances.size() == templates_.size());
    std::size_t closest = 0;
    for (std::size_t k = 1; k < distances.size(); ++k)
        if (distances[k] < distances[closest]) closest = k;
    if (options_.null_rejection && !(distances[closest] <= templates_[closest].threshold)) return std::nullopt;
    return closest;
}

std::optional<std::string> DtwClassifier::classify(const TimeSeries& s) const {
    const std::optional<std::size_t> k = decide(distances(s));
    if (!k) return std::nullopt;
    return templates_[*k].label;
}

std::map<std::string, DtwClassCounts> dtw_fold_counts(std::span<const DtwExample* const> train,
                                                      std::span<const DtwExample* const> test, DtwOptions options,
                                                      const DtwTrainingDistances* known) {
    const DtwClassifier classifier(train, options, known);
    std::map<std::string, DtwClassCounts> counts;
    for (const DtwTemplate& t : classifier.templates()) counts[t.label];
    for (const DtwExample* e : test) {
        const std::optional<std::string> given = classifier.classify(e->series);
        if (given == e->label) {
            ++counts[e->label].tp;
            continue;
        }
        ++counts[e->label].fn;
        if (given) ++counts[*given].fp;
    }
    return counts;
}

}  // namespace kinedex
