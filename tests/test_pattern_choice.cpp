// Learning as every front end does it (core/offline/pattern_choice.hpp): with several
// performers each is left out in turn; with one, learn_pattern's rule. And the pieces eval
// runs it with: the shared store of averaged templates, the job pool, left/right twins.
#include <algorithm>
#include <atomic>
#include <fstream>
#include <limits>
#include <map>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/eval.hpp"
#include "kinedex/core/offline/job_pool.hpp"
#include "kinedex/core/offline/labels.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/template_features.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

// Sim sessions' labelled clips as learn's clips: the columns in both sets, the seed as
// the performer.
struct SimClips {
    std::vector<ClipColumns> columns;
    std::vector<std::string> performer;
    std::vector<sim::Action> action;
};

SimClips sim_clips(std::initializer_list<std::uint64_t> seeds) {
    SimClips out;
    for (const std::uint64_t seed : seeds) {
        const sim::Session session = sim::make_session(sim::spec_for_duration(sim::all_actions(), 30, seed));
        const RigMap rig = map_rig(session.motion.skeleton, "sim");
        const Poses poses = compute_poses(session.motion, rig);
        const BodyUnits units = rest_body_units(session.motion.skeleton, rig);
        const std::vector<PatternCode> r31 = relational_codes(compute_features(poses, units));
        const std::vector<PatternCode> t39 = compute_template_features(poses, units);
        const int k = decimation_for(session.motion.fps);
        for (const sim::Label& l : session.labels) {
            const auto n = static_cast<std::size_t>(l.end - l.start), at = static_cast<std::size_t>(l.start);
            out.columns.push_back(
                {decimate(std::span(r31).subspan(at, n), k), decimate(std::span(t39).subspan(at, n), k)});
            out.performer.push_back("seed" + std::to_string(seed));
            out.action.push_back(l.action);
        }
    }
    return out;
}

struct Split {
    std::vector<LearnClip> examples, negatives;
};

Split split(const SimClips& c, sim::Action action, const std::string& without = "") {
    Split s;
    for (std::size_t i = 0; i < c.columns.size(); ++i)
        if (c.performer[i] != without)
            (c.action[i] == action ? s.examples : s.negatives).push_back({&c.columns[i], c.performer[i]});
    return s;
}

Pattern learned(const Split& s, const LearnChoiceOptions& options, LearnChoice* choice = nullptr,
                AveragedTemplates* store = nullptr) {
    Pattern p;
    LearnTemplateJob job;
    job.name = "squat";
    job.examples = s.examples;
    job.negatives = s.negatives;
    job.options = options;
    job.averaged = store;
    job.pattern = &p;
    job.choice = choice;
    EXPECT_TRUE(job.Validate());
    job.Run();
    return p;
}

// Each example's distance is the one it has to the template learned without its
// performer: what a performer never seen will be measured by.
TEST(PatternChoice, EachExampleIsMeasuredAgainstATemplateLearnedWithoutItsPerformer) {
    const SimClips clips = sim_clips({1, 2, 3});
    LearnChoiceOptions fixed;
    fixed.features = PatternFeatures::relational31;
    fixed.choose_region = false;
    LearnChoice choice;
    const Pattern p = learned(split(clips, sim::Action::squat), fixed, &choice);
    EXPECT_EQ(choice.performers, 3u);
    EXPECT_NE(choice.why.find("each of 3 performers left out in turn"), std::string::npos) << choice.why;
    std::vector<float> expected;
    for (const std::string held : {"seed1", "seed2", "seed3"}) {
        const Pattern without = learned(split(clips, sim::Action::squat, held), fixed);
        for (std::size_t i = 0; i < clips.columns.size(); ++i)
            if (clips.performer[i] == held && clips.action[i] == sim::Action::squat)
                expected.push_back(min_distance(tmpl(without), clips.columns[i][0]));
    }
    EXPECT_EQ(tmpl(p).example_distances, expected);
    // The threshold lets in every left-out performer's examples the negatives allow: sim's
    // squats are far from its other actions.
    for (float d : expected) EXPECT_LE(d, tmpl(p).threshold);
}

// The counts of a pattern as it is written: its examples' left-out distances and the
// negatives' against it, at its threshold.
Counts written_counts(const Pattern& p, const Split& s) {
    const MotionTemplate& t = tmpl(p);
    Counts c;
    for (float d : t.example_distances) c.add(d <= t.threshold, true);
    const auto set = static_cast<std::size_t>(t.features);
    for (const LearnClip& n : s.negatives) c.add(min_distance(t, (*n.columns)[set]) <= t.threshold, false);
    return c;
}

// The gap of a pattern as it is written: the nearest negative beyond its threshold less its
// farthest example's left-out distance within it.
float written_gap(const Pattern& p, const Split& s) {
    const MotionTemplate& t = tmpl(p);
    float farthest = 0, nearest = std::numeric_limits<float>::infinity();
    for (float d : t.example_distances)
        if (d <= t.threshold) farthest = std::max(farthest, d);
    const auto set = static_cast<std::size_t>(t.features);
    for (const LearnClip& n : s.negatives)
        if (const float d = min_distance(t, (*n.columns)[set]); d > t.threshold) nearest = std::min(nearest, d);
    return nearest - farthest;
}

// With three performers and negatives of theirs, the set is chosen by the pattern each
// set would write (its counts and gap computed here from the pattern itself), the fewest
// clips wrong winning, then the widest gap, a tie keeping the earlier set (docs/patterns.md:
// before 2026-12-25 the higher F1 won and a tie kept the earlier set, whatever the gap);
// what a performer left out gets at the inner cuts is measured (for the kind) but does not
// choose it.
TEST(PatternChoice, SeveralPerformersChooseTheSetByThePatternWritten) {
    const SimClips clips = sim_clips({1, 2, 3});
    LearnChoiceOptions every_feature;
    every_feature.choose_region = false;
    int compared = 0, differed = 0;  // actions compared; of them, where the sets' F1 differ
    for (const sim::Action action : sim::all_actions()) {
        const Split s = split(clips, action);
        if (s.examples.empty()) continue;
        LearnChoice free;
        const Pattern p = learned(s, every_feature, &free);
        ASSERT_TRUE(free.held_out) << free.why;
        EXPECT_NE(free.why.find("for a performer left out, the threshold cut without it"), std::string::npos)
            << free.why;
        // The mirror images, when negatives, are judged in the widest set: each set alone
        // below would judge them in itself. Compared where no run made them negatives.
        bool alike = !free.mirror_negatives;
        double best_f1 = -1, worst_f1 = 2;
        int best_errors = 0;
        float best_gap = 0;
        PatternFeatures best = PatternFeatures::relational31;
        for (const PatternFeatures f : {PatternFeatures::relational31, PatternFeatures::templates39}) {
            LearnChoiceOptions fixed = every_feature;
            fixed.features = f;
            LearnChoice one;
            const Pattern q = learned(s, fixed, &one);
            const Counts c = written_counts(q, s);
            const int errors = c.fp + c.fn;
            const float gap = written_gap(q, s);
            alike = alike && !one.mirror_negatives;
            if (best_f1 < 0 || errors < best_errors || (errors == best_errors && gap > best_gap))
                best_f1 = c.f1(), best_errors = errors, best_gap = gap, best = f;
            worst_f1 = std::min(worst_f1, c.f1());
        }
        if (!alike) continue;
        EXPECT_EQ(free.chosen.features, best) << free.why;
        EXPECT_EQ(written_counts(p, s).f1(), best_f1) << free.why;
        ++compared;
        differed += worst_f1 < best_f1;
    }
    EXPECT_GE(compared, 3);
    EXPECT_GE(differed, 1) << "no action where the choice matters";
}

// One performer: nothing to leave out, so learn_pattern's rule (docs/patterns.md).
TEST(PatternChoice, OnePerformerIsLearnedByTheRule) {
    const SimClips clips = sim_clips({4});
    const Split s = split(clips, sim::Action::squat);
    LearnChoice choice;
    const Pattern p = learned(s, {}, &choice);
    std::vector<std::vector<PatternCode>> ex, neg;
    for (const LearnClip& c : s.examples) ex.push_back((*c.columns)[0]);
    for (const LearnClip& c : s.negatives) neg.push_back((*c.columns)[0]);
    const Pattern rule = learn_pattern("squat", ex, neg, LearnOptions{});
    EXPECT_EQ(choice.chosen.name(), "31");
    EXPECT_EQ(tmpl(p).mt, tmpl(rule).mt);
    EXPECT_EQ(tmpl(p).threshold, tmpl(rule).threshold);
    EXPECT_EQ(tmpl(p).example_distances, tmpl(rule).example_distances);
    // The live page's call is the same job.
    const Pattern live = learn_template("squat", ex, neg, PatternFeatures::relational31);
    EXPECT_EQ(tmpl(live).mt, tmpl(rule).mt);
    EXPECT_EQ(tmpl(live).threshold, tmpl(rule).threshold);
    // From examples alone the rule's set is the 39.
    Split alone = s;
    alone.negatives.clear();
    EXPECT_EQ(tmpl(learned(alone, {}, &choice)).features, PatternFeatures::templates39);
}

// Learned with every choice open from four performers, the pattern finds the squats of
// sessions it has never seen and nothing else.
TEST(PatternChoice, TheChosenPatternCarriesOverToNewPerformers) {
    const SimClips train = sim_clips({1, 2, 3, 4}), fresh = sim_clips({100, 101});
    LearnChoice choice;
    const Pattern p = learned(split(train, sim::Action::squat), {}, &choice);
    EXPECT_FALSE(choice.why.empty());
    int found = 0, squats = 0, false_hits = 0;
    const auto set = static_cast<std::size_t>(tmpl(p).features);
    for (std::size_t i = 0; i < fresh.columns.size(); ++i) {
        const bool hit = min_distance(tmpl(p), fresh.columns[i][set]) <= tmpl(p).threshold;
        const bool squat = fresh.action[i] == sim::Action::squat;
        squats += squat, found += hit && squat, false_hits += hit && !squat;
    }
    EXPECT_GE(squats, 2);
    EXPECT_EQ(found, squats);
    EXPECT_EQ(false_hits, 0);
}

TEST(PatternChoice, SharedAveragedTemplatesChangeNothingAndAreComputedOnce) {
    const SimClips clips = sim_clips({1, 2, 3});
    const Split squats = split(clips, sim::Action::squat);
    AveragedTemplates store;
    const Pattern alone = learned(squats, {});
    const Pattern shared = learned(squats, {}, nullptr, &store);
    // Per set (the 31, the 39): one template without each of the three performers, one
    // from every example.
    EXPECT_EQ(store.size(), 2u * (3 + 1));
    const Pattern again = learned(squats, {}, nullptr, &store);
    EXPECT_EQ(store.size(), 2u * (3 + 1)) << "the same examples are averaged again";
    for (const Pattern* p : {&shared, &again}) {
        EXPECT_EQ(tmpl(*p).mt, tmpl(alone).mt);
        EXPECT_EQ(tmpl(*p).threshold, tmpl(alone).threshold);
        EXPECT_EQ(tmpl(*p).example_distances, tmpl(alone).example_distances);
    }
    // What is stored under the examples' key is their average.
    std::vector<const void*> key;
    std::vector<std::vector<PatternCode>> every;
    for (const LearnClip& e : squats.examples) key.push_back(e.columns), every.push_back((*e.columns)[0]);
    const auto& stored = store.get({PatternFeatures::relational31, LearnOptions{}.iterations, key},
                                   [] { return std::vector<TemplateColumn>(); });
    EXPECT_EQ(stored, averaged_columns(every, PatternFeatures::relational31, LearnOptions{}.iterations));
    // Another class's examples are other templates.
    learned(split(clips, sim::Action::jump), {}, nullptr, &store);
    EXPECT_EQ(store.size(), 4u * (3 + 1));
    int computed = 0;
    const AveragedTemplates::Key fresh{PatternFeatures::relational31, 3, {&clips}};
    for (int i = 0; i < 3; ++i) store.get(fresh, [&] { return std::vector<TemplateColumn>(++computed); });
    EXPECT_EQ(computed, 1);
    EXPECT_EQ(store.get(fresh, [] { return std::vector<TemplateColumn>(); }).size(), 1u);
}

// Examples whose performer is not known are never left out and are not a performer.
TEST(PatternChoice, AnExampleWithoutAPerformerIsNotOne) {
    const SimClips clips = sim_clips({1, 2});
    Split s = split(clips, sim::Action::squat);
    std::size_t named = 0;
    for (LearnClip& e : s.examples)
        if (e.performer == "seed2")
            e.performer.clear();
        else
            ++named;
    ASSERT_GT(named, 0u);
    ASSERT_LT(named, s.examples.size());
    LearnChoice choice;
    const Pattern one = learned(s, {}, &choice);
    EXPECT_EQ(choice.performers, 1u);
    EXPECT_NE(choice.why.find("one performer"), std::string::npos) << choice.why;
    // With a second named performer, the unnamed examples stay in every inner template and
    // have no left-out distance of their own.
    for (LearnClip& e : s.examples)
        if (e.performer.empty() && &e == &s.examples.back()) e.performer = "other";
    const Pattern two = learned(s, {}, &choice);
    EXPECT_EQ(choice.performers, 2u);
    EXPECT_EQ(tmpl(two).example_distances.size(), named + 1);
}

TEST(PatternChoice, ASetNamedThatTheClipsHaveNoColumnsInIsRefused) {
    const SimClips clips = sim_clips({1, 2});  // the 31 and the 39 only
    LearnChoiceOptions o;
    o.features = PatternFeatures::directional51;
    EXPECT_TRUE(candidate_features(split(clips, sim::Action::squat).examples, {}, o).empty());
    try {
        learned(split(clips, sim::Action::squat), o);
        FAIL() << "learned in a set without columns";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("directional51"), std::string::npos) << e.what();
    }
}

TEST(PatternChoice, TheJobPoolRunsEveryJobOnce) {
    for (const unsigned threads : {1u, 2u, 7u}) {
        for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{100}}) {
            std::vector<std::atomic<int>> runs(n);
            std::vector<std::function<void()>> jobs;
            for (std::size_t i = 0; i < n; ++i) jobs.emplace_back([&, i] { ++runs[i]; });
            jobs_on_threads(threads)(jobs);
            for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(runs[i], 1) << threads << " threads, job " << i;
        }
    }
}

TEST(PatternChoice, LeftAndRightTwins) {
    EXPECT_EQ(left_right_twin("walk-turn-left"), "walk-turn-right");
    EXPECT_EQ(left_right_twin("raise-up-right-hand"), "raise-up-left-hand");
    EXPECT_EQ(left_right_twin("kickLeftFoot"), "kickRightFoot");
    EXPECT_EQ(left_right_twin("walk"), std::nullopt);
    EXPECT_EQ(left_right_twin("kickLFront1Reps"), std::nullopt) << "an initial is not a side";
}

TEST(PatternChoice, LabelsSayWhoPerformedEachClip) {
    const auto dir = scratch_dir("labels_actor");
    {
        std::ofstream f(dir / "labels.tsv");
        f << "path\tactor\tclass\na.bvh\tbd\tsquat\nb.bvh\tdg\tjog\n";
    }
    const std::vector<LabelledClip> l = read_labels((dir / "labels.tsv").string());
    ASSERT_EQ(l.size(), 2u);
    EXPECT_EQ(l[0].performer, "bd");
    EXPECT_EQ(l[1].performer, "dg");
    EXPECT_EQ(l[1].label, "jog");
}

}  // namespace
}  // namespace kinedex::test
