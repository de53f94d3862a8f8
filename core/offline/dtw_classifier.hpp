// A whole-clip DTW classifier, the method of the Gesture Recognition Toolkit's DTW
// (nickgillian/grt, GRT/ClassificationModules/DTW/DTW.cpp; docs/design.md, "The DTW
// peer"): one template per class, the example whose mean DTW distance to the class's other
// examples is the smallest; a clip goes to the closest template, or to none (null) when
// that distance is above the template's threshold, the mean of its training distances plus
// a coefficient times their standard deviation. Unconstrained warping, no scaling, no
// z-normalisation, no offset by the first sample (GRT's defaults, its band switched off).
// The peer kinedex's patterns are compared with in `eval`.
#pragma once
#include <cstddef>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "kinedex/core/offline/jobs.hpp"

namespace kinedex {

// Frames of `dims` values each, frame after frame.
struct TimeSeries {
    std::size_t dims = 0;
    std::vector<double> values;
    std::size_t frames() const { return dims ? values.size() / dims : 0; }
    const double* frame(std::size_t f) const { return values.data() + f * dims; }
};

// The rolling rows one DTW distance needs, kept between calls so that a distance
// allocates nothing once they are as long as the longest series met.
struct DtwRows {
    std::vector<double> cost[2], path_sum[2][2];
    std::vector<std::size_t> path_length[2][2];
};

// GRT's DTW distance of a against b: the accumulated cost matrix D of the Euclidean
// distances between frames (steps right, down and diagonal, unconstrained), its warping
// path traced back from the last cell to the first choosing the smallest neighbour, and
// the mean of D over the path's cells (not of the frame distances: D's own values).
// Ties on the way back go to the diagonal, then to a's previous frame (GRT's order); so
// the distance is not symmetric on ties. O(|a|·|b|) time, O(|b|) memory.
double dtw_distance(const TimeSeries& a, const TimeSeries& b, DtwRows& rows);
double dtw_distance(const TimeSeries& a, const TimeSeries& b);
// Both dtw_distance(a, b) and dtw_distance(b, a), from one cost matrix.
std::pair<double, double> dtw_distances_both_ways(const TimeSeries& a, const TimeSeries& b, DtwRows& rows);

struct DtwExample {
    TimeSeries series;
    std::string label;
};

// A class's template: its chosen example, and the distances from it to the class's other
// examples (their mean and sample standard deviation; both 0 with fewer than three
// examples, as in GRT).
struct DtwTemplate {
    std::string label;
    TimeSeries series;
    std::size_t example = 0;  // index of the chosen one among the class's examples, in order
    double mean = 0, sigma = 0;
    double threshold = 0;  // mean + coefficient · sigma
};

// What training compares (both ways between every two examples of one class), computed
// once for every fold that trains on some of the same examples.
class DtwTrainingDistances {
public:
    // The examples stay where they are (they are known by address). run_jobs: the pairs
    // cut into one job per example.
    explicit DtwTrainingDistances(std::span<const DtwExample* const> examples, const RunJobs& run_jobs = {});
    // dtw_distance(a->series, b->series), a and b two of the examples, of one class.
    double operator()(const DtwExample* a, const DtwExample* b) const;

private:
    std::map<std::pair<const DtwExample*, const DtwExample*>, double> distances_;
};

struct DtwOptions {
    bool null_rejection = true;
    double null_rejection_coefficient = 5;  // chosen by leave-one-actor-out on HDM05 (docs/design.md)
};

class DtwClassifier {
public:
    // Classes in the order of their first example. Every example has the same dims. Given
    // `known`, the training distances are looked up there (it holds the examples).
    explicit DtwClassifier(std::span<const DtwExample* const> examples, DtwOptions options = {},
                           const DtwTrainingDistances* known = nullptr);

    const std::vector<DtwTemplate>& templates() const { return templates_; }
    // Thresholds for another coefficient, from the same training distances.
    void set_null_rejection_coefficient(double coefficient);

    // The distance of every template to s (template first), in templates() order.
    std::vector<double> distances(const TimeSeries& s) const;
    // The closest template (the first of equals), or none when its distance is above its
    // threshold (and null rejection is on).
    std::optional<std::size_t> decide(std::span<const double> distances) const;
    // The class of s, or none (null).
    std::optional<std::string> classify(const TimeSeries& s) const;

private:
    DtwOptions options_;
    std::vector<DtwTemplate> templates_;
};

struct DtwClassCounts {
    int tp = 0, fp = 0, fn = 0;
    double f1() const { return 2.0 * tp / (2 * tp + fp + fn > 0 ? 2 * tp + fp + fn : 1); }
    DtwClassCounts& operator+=(const DtwClassCounts& o) {
        tp += o.tp, fp += o.fp, fn += o.fn;
        return *this;
    }
};

// One fold: the classifier trained on `train`, every clip of `test` classified. Per class
// (of either side): a test clip of class c given c is a tp of c; given another class d, a fp
// of d and a fn of c; given none, a fn of c.
std::map<std::string, DtwClassCounts> dtw_fold_counts(std::span<const DtwExample* const> train,
                                                      std::span<const DtwExample* const> test, DtwOptions options = {},
                                                      const DtwTrainingDistances* known = nullptr);

}  // namespace kinedex
