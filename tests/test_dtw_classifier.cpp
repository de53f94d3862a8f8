// The DTW peer (core/offline/dtw_classifier, dtw_poses): GRT's distance, template choice
// and null rejection on hand-made series with hand-computed values, against a plain
// full-matrix port of GRT's trace back, and leave-one-actor-out on the real data.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "kinedex/core/offline/dtw_classifier.hpp"
#include "kinedex/core/offline/dtw_poses.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/runtime/joints.hpp"
#include "tests/test_support.hpp"

namespace kinedex {
namespace {

TimeSeries series(std::size_t dims, std::vector<double> values) {
    return TimeSeries{dims, std::move(values)};
}
TimeSeries scalar(std::vector<double> values) {
    return series(1, std::move(values));
}

// GRT's computeDistance as it is written: the whole accumulated cost matrix, then the way
// back from the last cell (ties: up, then left, then the diagonal if not larger), summing
// D over the path from its end.
double full_matrix_distance(const TimeSeries& a, const TimeSeries& b) {
    const std::size_t m = a.frames(), n = b.frames();
    std::vector<std::vector<double>> d(m, std::vector<double>(n));
    for (std::size_t i = 0; i < m; ++i)
        for (std::size_t j = 0; j < n; ++j) {
            double c = 0;
            for (std::size_t k = 0; k < a.dims; ++k)
                c += (a.frame(i)[k] - b.frame(j)[k]) * (a.frame(i)[k] - b.frame(j)[k]);
            c = std::sqrt(c);
            if (i == 0 && j == 0)
                d[i][j] = c;
            else if (i == 0)
                d[i][j] = c + d[i][j - 1];
            else if (j == 0)
                d[i][j] = c + d[i - 1][j];
            else
                d[i][j] = c + std::min({d[i - 1][j - 1], d[i - 1][j], d[i][j - 1]});
        }
    std::size_t i = m - 1, j = n - 1;
    double total = d[i][j], cells = 1;
    while (i != 0 || j != 0) {
        if (i == 0)
            --j;
        else if (j == 0)
            --i;
        else {
            double v = std::numeric_limits<double>::max();
            int step = 0;
            if (d[i - 1][j] < v) v = d[i - 1][j], step = 1;
            if (d[i][j - 1] < v) v = d[i][j - 1], step = 2;
            if (d[i - 1][j - 1] <= v) step = 3;
            if (step != 2) --i;
            if (step != 1) --j;
        }
        total += d[i][j];
        ++cells;
    }
    return total / cells;
}

TEST(DtwDistance, IsTheMeanOfTheAccumulatedCostAlongThePath) {
    // Frame distances |a_i - b_j|:  D (accumulated):
    //   a=0: 0 2                     0 2
    //   a=1: 1 1                     1 1
    //   a=2: 2 0                     3 1
    // Back from (2,1): up D=1, left D=3, diagonal D=1 -> diagonal (ties go there) to (1,0),
    // then up to (0,0): D 1 + 1 + 0 over 3 cells. (The classic DTW cost would be 1, or 1/3
    // per cell.)
    EXPECT_DOUBLE_EQ(dtw_distance(scalar({0, 1, 2}), scalar({0, 2})), 2.0 / 3);
    EXPECT_DOUBLE_EQ(dtw_distance(scalar({0, 2}), scalar({0, 1, 2})), 2.0 / 3);
    // Frames are compared by Euclidean distance: (0,0)-(0,0) then (3,4)-(0,0) = 5, D 0 and 5.
    EXPECT_DOUBLE_EQ(dtw_distance(series(2, {0, 0, 3, 4}), series(2, {0, 0})), 2.5);
    EXPECT_DOUBLE_EQ(dtw_distance(scalar({7}), scalar({4})), 3);
    EXPECT_DOUBLE_EQ(dtw_distance(scalar({1, 2, 3}), scalar({1, 2, 3})), 0);
}

TEST(DtwDistance, TiesOnTheWayBackGoAsGrtsDo) {
    // a = (0, 2, 0), b = (1, 0, 1): D = 1 1 2
    //                                   2 3 2
    //                                   3 2 3
    // Back from (2,2): up 2, left 2, diagonal 3 -> up (GRT's order) to (1,2); there up 2,
    // left 3, diagonal 1 -> (0,1); then left to (0,0): (3 + 2 + 1 + 1) / 4. Left first would
    // go (2,1), (1,0), (0,0): (3 + 2 + 2 + 1) / 4, which is b against a.
    DtwRows rows;
    EXPECT_DOUBLE_EQ(dtw_distance(scalar({0, 2, 0}), scalar({1, 0, 1})), 7.0 / 4);
    EXPECT_DOUBLE_EQ(dtw_distance(scalar({1, 0, 1}), scalar({0, 2, 0})), 8.0 / 4);
    EXPECT_EQ(dtw_distances_both_ways(scalar({0, 2, 0}), scalar({1, 0, 1}), rows), std::make_pair(7.0 / 4, 8.0 / 4));
    // a = (0, 0), b = (0, 1): D = 0 1 / 0 1. From (1,1): up 1, left 0, diagonal 0 -> the
    // diagonal (not larger than the smallest): (1 + 0) / 2; left would give (1 + 0 + 0) / 3.
    EXPECT_DOUBLE_EQ(dtw_distance(scalar({0, 0}), scalar({0, 1})), 0.5);
    EXPECT_DOUBLE_EQ(full_matrix_distance(scalar({0, 2, 0}), scalar({1, 0, 1})), 7.0 / 4);
}

TEST(DtwDistance, MatchesTheFullMatrixTraceBackOnRandomSeries) {
    std::mt19937 rng(36);
    DtwRows rows;
    for (int trial = 0; trial < 400; ++trial) {
        // Small integers make ties common; wider reals make them rare.
        const bool integers = trial % 2 == 0;
        const std::size_t dims = integers ? 1 : 1 + rng() % 5;
        auto make = [&] {
            TimeSeries s{dims, {}};
            const std::size_t frames = 1 + rng() % 9;
            for (std::size_t v = 0; v < frames * dims; ++v)
                s.values.push_back(integers ? static_cast<double>(rng() % 3) : std::normal_distribution<>()(rng));
            return s;
        };
        const TimeSeries a = make(), b = make();
        const double ab = full_matrix_distance(a, b), ba = full_matrix_distance(b, a);
        EXPECT_NEAR(dtw_distance(a, b, rows), ab, 1e-12 * (1 + ab)) << trial;
        const auto [both_ab, both_ba] = dtw_distances_both_ways(a, b, rows);
        EXPECT_NEAR(both_ab, ab, 1e-12 * (1 + ab)) << trial;
        EXPECT_NEAR(both_ba, ba, 1e-12 * (1 + ba)) << trial;
    }
}

// Single-frame examples: the DTW distance of two is |x - y|.
std::vector<DtwExample> two_classes() {
    return {{scalar({0}), "a"},  {scalar({10}), "b"}, {scalar({1}), "a"},
            {scalar({11}), "b"}, {scalar({3}), "a"},  {scalar({12}), "b"}};
}
std::vector<const DtwExample*> pointers(const std::vector<DtwExample>& v) {
    std::vector<const DtwExample*> out;
    for (const DtwExample& e : v) out.push_back(&e);
    return out;
}

TEST(DtwClassifier, TheTemplateIsTheExampleClosestOnAverageAndItsThresholdMeanPlusCoefficientSigmas) {
    const std::vector<DtwExample> ex = two_classes();
    const DtwClassifier c(pointers(ex), {true, 2});
    ASSERT_EQ(c.templates().size(), 2u);
    // Class a: 0, 1, 3. Mean distances to the others: 0 -> (1+3)/2 = 2, 1 -> (1+2)/2 = 1.5,
    // 3 -> (3+2)/2 = 2.5: the template is 1 (the second example), its distances 1 and 2,
    // mean 1.5, sample standard deviation sqrt((0.25+0.25)/1).
    const DtwTemplate& a = c.templates()[0];
    EXPECT_EQ(a.label, "a");
    EXPECT_EQ(a.example, 1u);
    EXPECT_EQ(a.series.values, std::vector<double>{1});
    EXPECT_DOUBLE_EQ(a.mean, 1.5);
    EXPECT_DOUBLE_EQ(a.sigma, std::sqrt(0.5));
    EXPECT_DOUBLE_EQ(a.threshold, 1.5 + 2 * std::sqrt(0.5));
    // Class b: 10, 11, 12: the template 11, distances 1 and 1, sigma 0.
    const DtwTemplate& b = c.templates()[1];
    EXPECT_EQ(b.label, "b");
    EXPECT_EQ(b.example, 1u);
    EXPECT_DOUBLE_EQ(b.mean, 1);
    EXPECT_DOUBLE_EQ(b.sigma, 0);
    EXPECT_DOUBLE_EQ(b.threshold, 1);
}

TEST(DtwClassifier, GivesTheClosestTemplateUnlessItIsBeyondItsThreshold) {
    const std::vector<DtwExample> ex = two_classes();
    DtwClassifier c(pointers(ex), {true, 2});
    const std::vector<double> d = c.distances(scalar({11.5}));
    ASSERT_EQ(d.size(), 2u);
    EXPECT_DOUBLE_EQ(d[0], 10.5);
    EXPECT_DOUBLE_EQ(d[1], 0.5);
    EXPECT_EQ(c.classify(scalar({11.5})), "b");
    EXPECT_EQ(c.classify(scalar({12})), "b");             // 1, at the threshold
    EXPECT_EQ(c.classify(scalar({12.5})), std::nullopt);  // 1.5 > 1
    EXPECT_EQ(c.classify(scalar({3.5})), "a");            // 2.5 <= 1.5 + 2 * 0.707
    c.set_null_rejection_coefficient(1);
    EXPECT_DOUBLE_EQ(c.templates()[0].threshold, 1.5 + std::sqrt(0.5));
    EXPECT_EQ(c.classify(scalar({3.5})), std::nullopt);  // 2.5 > 2.207
    const DtwClassifier open(pointers(ex), {false, 1});
    EXPECT_EQ(open.classify(scalar({100})), "b");
    EXPECT_EQ(open.decide(std::vector<double>{2, 2}), 0u);  // the first of equals
}

TEST(DtwClassifier, FewerThanThreeExamplesLeaveAThresholdOfZero) {
    const std::vector<DtwExample> ex = {{scalar({0}), "a"}, {scalar({2}), "a"}, {scalar({5}), "b"}};
    const DtwClassifier c(pointers(ex), {true, 5});
    EXPECT_EQ(c.templates()[0].example, 0u);  // both at mean 2: the first
    EXPECT_DOUBLE_EQ(c.templates()[0].threshold, 0);
    EXPECT_DOUBLE_EQ(c.templates()[1].threshold, 0);
    EXPECT_EQ(c.classify(scalar({0})), "a");
    EXPECT_EQ(c.classify(scalar({0.5})), std::nullopt);
}

TEST(DtwClassifier, FoldCountsAreTruePositivesFalsePositivesAndMissesPerClass) {
    const std::vector<DtwExample> train = two_classes();
    // 1.2 -> a (right); 11.5 labelled a -> b (a miss of a, a false b); 20 labelled b -> null
    // (a miss of b); a clip of a class not trained is a miss of it.
    const std::vector<DtwExample> test = {
        {scalar({1.2}), "a"}, {scalar({11.5}), "a"}, {scalar({20}), "b"}, {scalar({1}), "c"}};
    const auto counts = dtw_fold_counts(pointers(train), pointers(test), {true, 2});
    ASSERT_EQ(counts.size(), 3u);
    EXPECT_EQ(counts.at("a").tp, 1);
    EXPECT_EQ(counts.at("a").fp, 1);  // c's clip, given a
    EXPECT_EQ(counts.at("a").fn, 1);
    EXPECT_EQ(counts.at("b").tp, 0);
    EXPECT_EQ(counts.at("b").fp, 1);
    EXPECT_EQ(counts.at("b").fn, 1);
    EXPECT_EQ(counts.at("c").fn, 1);
    EXPECT_DOUBLE_EQ(counts.at("a").f1(), 2.0 / 4);
    EXPECT_DOUBLE_EQ(counts.at("b").f1(), 0);
}

TEST(DtwClassifier, TrainingDistancesAreComputedOnceForEveryFoldAndLookedUp) {
    const std::vector<DtwExample> ex = {
        {scalar({0, 2, 0}), "a"}, {scalar({1, 0, 1}), "a"}, {scalar({4}), "b"}, {scalar({0, 1}), "a"}};
    const std::vector<const DtwExample*> all = pointers(ex);
    std::size_t jobs_run = 0;
    const DtwTrainingDistances known(all, [&](std::span<const std::function<void()>> jobs) {
        for (std::size_t j = jobs.size(); j-- > 0;) jobs[j](), ++jobs_run;  // any order
    });
    EXPECT_EQ(jobs_run, ex.size());
    EXPECT_DOUBLE_EQ(known(all[0], all[1]), 7.0 / 4);  // as in TiesOnTheWayBackGoAsGrtsDo
    EXPECT_DOUBLE_EQ(known(all[1], all[0]), 8.0 / 4);
    EXPECT_DOUBLE_EQ(known(all[3], all[1]), dtw_distance(ex[3].series, ex[1].series));
    const std::vector<const DtwExample*> fold = {all[0], all[1], all[3], all[2]};
    const DtwClassifier computed(fold, {true, 3}), looked_up(fold, {true, 3}, &known);
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(looked_up.templates()[k].example, computed.templates()[k].example);
        EXPECT_DOUBLE_EQ(looked_up.templates()[k].threshold, computed.templates()[k].threshold);
    }
}

TEST(DtwPoses, RootRelativeHipAxisOnXInHeightsAt30Hz) {
    const test::Pose t = test::t_pose();
    Poses poses;
    poses.fps = 120;
    poses.frames = 8;
    const float yaw = 1.1f, height = 1.7f;
    const Vec3 shift{5, 0.2f, -3};
    for (int f = 0; f < poses.frames; ++f)
        for (std::size_t j = 0; j < kJointCount; ++j) {
            const Vec3 p = t[j];
            const float turn = yaw + 0.1f * static_cast<float>(f);  // the facing changes every frame
            poses.joints.push_back(
                Vec3{std::cos(turn) * p.x + std::sin(turn) * p.z, p.y, -std::sin(turn) * p.x + std::cos(turn) * p.z} +
                shift);
        }
    const TimeSeries s = dtw_pose_series(poses, height);
    ASSERT_EQ(s.dims, 3 * kJointCount);
    ASSERT_EQ(s.frames(), 2u);  // frames 0 and 4
    for (std::size_t f = 0; f < 2; ++f)
        for (std::size_t j = 0; j < kJointCount; ++j) {
            const Vec3 want = (t[j] - t[root]) * (1 / height);  // the T-pose's hips lie along X already
            EXPECT_NEAR(s.frame(f)[3 * j], want.x, 1e-5) << f << " " << j;
            EXPECT_NEAR(s.frame(f)[3 * j + 1], want.y, 1e-5) << f << " " << j;
            EXPECT_NEAR(s.frame(f)[3 * j + 2], want.z, 1e-5) << f << " " << j;
        }
    poses.fps = 30;
    EXPECT_EQ(dtw_pose_series(poses, height, 2, 7).frames(), 5u);
}

// Real data: leave-one-actor-out (a style as an actor) classifying each labelled clip.
struct ActorClip {
    DtwExample example;
    std::string actor;
};

std::vector<ActorClip> read_labelled(const std::string& dir) {
    std::ifstream in(dir + "/labels.tsv");
    std::string line;
    std::getline(in, line);
    std::vector<std::string> header;
    for (std::stringstream ss(line); std::getline(ss, line, '\t');) header.push_back(line);
    auto col = [&](const std::string& name) {
        return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
    };
    const std::size_t path = col("path"), actor = col("actor"), cls = col("class");
    std::vector<ActorClip> out;
    MotionLoader loader;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        std::vector<std::string> f;
        for (std::stringstream ss(line); std::getline(ss, line, '\t');) f.push_back(line);
        const LoadedMotion lm = loader.load(dir + "/" + f.at(path));
        out.push_back({{dtw_pose_series(lm.poses, lm.units.body_length), f.at(cls)}, f.at(actor)});
    }
    return out;
}

double mean_f1(const std::map<std::string, DtwClassCounts>& counts) {
    double s = 0;
    for (const auto& [c, k] : counts) s += k.f1();
    return counts.empty() ? 0 : s / static_cast<double>(counts.size());
}

// Per null rejection coefficient, the per-class counts over every fold: each fold's
// templates trained once, each held-out clip's distances computed once.
std::map<double, std::map<std::string, DtwClassCounts>> leave_one_actor_out(const std::vector<ActorClip>& clips,
                                                                            const std::vector<double>& coefficients) {
    std::set<std::string> actors;
    for (const ActorClip& c : clips) actors.insert(c.actor);
    std::vector<const DtwExample*> all;
    for (const ActorClip& c : clips) all.push_back(&c.example);
    const DtwTrainingDistances known(all);
    std::map<double, std::map<std::string, DtwClassCounts>> out;
    for (const std::string& held : actors) {
        std::vector<const DtwExample*> train, test;
        for (const ActorClip& c : clips) (c.actor == held ? test : train).push_back(&c.example);
        DtwClassifier classifier(train, {}, &known);
        std::vector<std::vector<double>> distances;
        for (const DtwExample* e : test) distances.push_back(classifier.distances(e->series));
        for (const double coefficient : coefficients) {
            classifier.set_null_rejection_coefficient(coefficient);
            std::map<std::string, DtwClassCounts>& counts = out[coefficient];
            for (std::size_t i = 0; i < test.size(); ++i) {
                const std::optional<std::size_t> k = classifier.decide(distances[i]);
                const std::string& truth = test[i]->label;
                if (k && classifier.templates()[*k].label == truth) {
                    ++counts[truth].tp;
                    continue;
                }
                ++counts[truth].fn;
                if (k) ++counts[classifier.templates()[*k].label].fp;
            }
        }
    }
    return out;
}

void print_sweep(const char* name, const std::map<double, std::map<std::string, DtwClassCounts>>& sweep) {
    for (const auto& [coefficient, counts] : sweep)
        std::printf("%s: null rejection coefficient %4.1f: mean F1 %.3f\n", name, coefficient, mean_f1(counts));
    for (const auto& [c, k] : sweep.at(5))
        std::printf("%s:   coefficient 5: %-30s F1 %.3f (tp %d fp %d fn %d)\n", name, c.c_str(), k.f1(), k.tp, k.fp,
                    k.fn);
}

const std::vector<double> kCoefficients = {1, 2, 3, 4, 5, 6, 8, 10};

TEST(DtwClassifierRealData, Hdm05LeaveOneActorOut) {
    KINEDEX_REQUIRE_DATA();
    const std::vector<ActorClip> clips = read_labelled(test::data_dir() + "/hdm05");
    ASSERT_EQ(clips.size(), 189u);
    const auto sweep = leave_one_actor_out(clips, kCoefficients);
    print_sweep("hdm05", sweep);
    // GRT's own DTW at commit 2ab6bea on the same clips so prepared: 0.946 (issue 36).
    EXPECT_NEAR(mean_f1(sweep.at(5)), 0.946, 0.02);
    // The fold helper, with the distances computed for it or looked up, counts as the sweep.
    std::vector<const DtwExample*> train, test;
    for (const ActorClip& c : clips) (c.actor == "bd" ? test : train).push_back(&c.example);
    const DtwTrainingDistances known(train);
    const auto fold = dtw_fold_counts(train, test), looked_up = dtw_fold_counts(train, test, {}, &known);
    int tp = 0;
    for (const auto& [c, k] : fold) {
        tp += k.tp;
        EXPECT_EQ(looked_up.at(c).tp, k.tp) << c;
        EXPECT_EQ(looked_up.at(c).fp, k.fp) << c;
        EXPECT_EQ(looked_up.at(c).fn, k.fn) << c;
    }
    EXPECT_GT(tp, static_cast<int>(test.size()) * 8 / 10);
}

TEST(DtwClassifierRealData, Bandai2LeaveOneStyleOut) {
    KINEDEX_REQUIRE_DATA();
    const std::vector<ActorClip> clips = read_labelled(test::data_dir() + "/bandai2");
    ASSERT_EQ(clips.size(), 210u);
    const auto sweep = leave_one_actor_out(clips, kCoefficients);
    print_sweep("bandai2", sweep);
    EXPECT_GT(mean_f1(sweep.at(5)), 0.5);
}

}  // namespace
}  // namespace kinedex
