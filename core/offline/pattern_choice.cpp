#include "kinedex/core/offline/pattern_choice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <limits>
#include <set>

#include "kinedex/core/offline/column_choice.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/examples_alone_choice.hpp"
#include "kinedex/core/offline/mirror.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/threshold_gap.hpp"
#include "kinedex/core/offline/two_performer_choice.hpp"

namespace kinedex {
namespace {

using Sequence = std::vector<PatternCode>;

Sequence sequence(const LearnClip& c, PatternFeatures set) {
    const std::span<const PatternCode> s = columns_in(*c.columns, set);
    return {s.begin(), s.end()};
}

// Clips found and missed at a threshold.
struct Tally {
    long tp = 0, fp = 0, fn = 0;
    double f1() const { return 2.0 * static_cast<double>(tp) / std::max(1.0, 2.0 * tp + fp + fn); }
    long errors() const { return fp + fn; }
};

Tally tally(const std::vector<float>& pos, const std::vector<float>& neg, float tau) {
    Tally t;
    t.tp = std::count_if(pos.begin(), pos.end(), [&](float d) { return d <= tau; });
    t.fn = static_cast<long>(pos.size()) - t.tp;
    t.fp = std::count_if(neg.begin(), neg.end(), [&](float d) { return d <= tau; });
    return t;
}

// One candidate: every example's distance to the template learned without its performer
// (what a performer never seen is measured by), and the negatives' to the template learned
// from every example (what a false hit is measured by).
struct Candidate {
    TemplateChoice choice;
    std::vector<float> pos, neg;
    std::vector<std::string> pos_performer;  // whose example each of `pos` is
    // Measured (kMeasuredPerformers): each performer's negatives against the template
    // learned without its performer, and what a performer left out gets (LearnChoice::held_out).
    std::vector<float> held_neg;
    std::vector<std::string> held_neg_performer;
    std::vector<float>
        held_mirror;  // the examples' mirror images, as `pos` against the template without their performer
    Counts held_out;
    std::vector<float> mirror;   // the examples' mirror images against the template from every example
    std::vector<float> still;    // examples alone: each example held still against it (held_still_poses), in order
    std::vector<float> at_rest;  // examples alone: each example at rest against it (at_rest_poses), in order
    std::vector<float> walked;   // examples alone: each example walked against it (walked_sequence), in order
    MotionTemplate final;        // from every example
    float threshold = 0;
    Tally at_threshold;
};

// The set a template is learned in when nothing can be measured (one performer, or no
// negatives): learn's default for it, if the clips have it; else the first candidate.
PatternFeatures rule_set(const std::vector<PatternFeatures>& candidates, bool with_negatives) {
    const PatternFeatures preferred = default_template_features(with_negatives);
    return std::find(candidates.begin(), candidates.end(), preferred) != candidates.end() ? preferred
                                                                                          : candidates.front();
}

// A region replaces every feature only with at least this many clips fewer wrong in the
// inner folds: one clip is within the noise of a dozen examples (docs/design.md, "A
// template's region").
constexpr long kRegionMarginClips = 2;

// The set with the most features (the one that tells a motion from its mirror image best:
// only the directional51 tells a left turn from a right one).
PatternFeatures widest_set(const std::vector<PatternFeatures>& candidates) {
    return *std::max_element(candidates.begin(), candidates.end(),
                             [](PatternFeatures a, PatternFeatures b) { return feature_count(a) < feature_count(b); });
}

Sequence mirrored_sequence(const LearnClip& c, PatternFeatures set) {
    Sequence s = sequence(c, set);
    for (PatternCode& code : s) code = mirror_code(set, code);
    return s;
}

std::vector<std::optional<FeatureSet>> candidate_regions(const LearnChoiceOptions& o) {
    if (!o.choose_region) return {o.region};
    return {std::nullopt, FeatureSet::lower, FeatureSet::upper};
}

double seconds_of(std::size_t columns) {
    return static_cast<double>(columns) / kTemplateRate;
}

void set_durations(MotionTemplate& t, std::span<const LearnClip> examples) {
    double lo = 1e9, hi = 0;
    for (const LearnClip& e : examples) {
        const std::size_t n = columns_in(*e.columns, t.features).size();
        if (n == 0) continue;
        lo = std::min(lo, seconds_of(n)), hi = std::max(hi, seconds_of(n));
    }
    t.min_seconds = lo, t.max_seconds = hi;
}

// One performer: leave-one-example-out distances and learn_pattern's threshold, below the
// examples' mirror images when the motion is not its own mirror image.
Pattern learn_one_performer(const LearnTemplateJob& job, const std::vector<PatternFeatures>& candidates,
                            LearnChoice& choice) {
    const bool with_negatives = !job.negatives.empty();
    LearnOptions o;
    o.gray_delta = job.options.gray_delta;
    o.iterations = job.options.iterations;
    o.features = job.options.features ? *job.options.features : rule_set(candidates, with_negatives);
    o.region = job.options.choose_region ? std::nullopt : job.options.region;
    std::vector<Sequence> ex, neg;
    for (const LearnClip& c : job.examples) ex.push_back(sequence(c, o.features));
    for (const LearnClip& c : job.negatives) neg.push_back(sequence(c, o.features));
    choice.chosen = {o.features, o.region};
    choice.why = fmt::format(
        "one performer: {}{}, threshold from the examples' leave-one-out distances{}", choice.chosen.name(),
        job.options.features ? std::string(" as named")
                             : fmt::format(" by the rule for one performer ({})",
                                           with_negatives ? "with negatives the 31" : "from examples alone the 39"),
        with_negatives
            ? " against the negatives"
            : fmt::format(" kept within {:.2f}-{:.2f}", kExamplesOnlyThresholds.lo, kExamplesOnlyThresholds.hi));
    Pattern p = learn_pattern(job.name, ex, neg, o);
    // The examples' mirror images as negatives when the motion is not its own mirror image.
    MotionTemplate& t = *p.motion_template();
    std::vector<float> mirror;
    for (const LearnClip& c : job.examples)
        if (const Sequence m = mirrored_sequence(c, o.features); !m.empty()) mirror.push_back(min_distance(t, m));
    if (!differs_from_mirror_image(mirror, t.example_distances)) return p;
    choice.mirror_negatives = true;
    choice.why +=
        fmt::format("; the examples' mirror images as negatives (median distance {:.3f} against {:.3f} left out)",
                    median(mirror), median(t.example_distances));
    if (neg.empty()) {
        t.threshold = std::min(t.threshold, choose_threshold(t.example_distances, mirror));
    } else {
        for (const Sequence& n : neg)
            if (!n.empty()) mirror.push_back(min_distance(t, n));
        t.threshold = choose_threshold(t.example_distances, mirror);
    }
    return p;
}

std::string score_list(const std::vector<Candidate>& all, const TemplateChoice& chosen,
                       const std::function<Counts(const Candidate&)>& score) {
    std::string out;
    for (const Candidate& c : all)
        if (!(c.choice == chosen))
            out += fmt::format("{}{} {:.3f}", out.empty() ? "" : ", ", c.choice.name(), score(c).f1());
    return out;
}

Counts counts_of(const Tally& t) {
    Counts c;
    c.tp = static_cast<int>(t.tp), c.fp = static_cast<int>(t.fp), c.fn = static_cast<int>(t.fn);
    return c;
}

// What a performer never seen gets: each performer left out in turn, the candidate's
// template learned without it, the threshold cut from the other performers' distances
// (their examples' left out, their negatives' and mirror images' against the template from
// every example, as the threshold in use is cut), and counted on the left-out performer's
// examples and negatives (and, when they are negatives, its examples' mirror images).
Counts held_out_counts(const Candidate& k, const std::set<std::string>& performers,
                       const std::vector<std::string>& neg_performer, bool mirror_negatives) {
    assert(neg_performer.size() == k.neg.size());
    Counts c;
    for (const std::string& held : performers) {
        std::vector<float> pos, neg;
        for (std::size_t i = 0; i < k.pos.size(); ++i)
            if (k.pos_performer[i] != held) pos.push_back(k.pos[i]);
        for (std::size_t i = 0; i < k.neg.size(); ++i)
            if (neg_performer[i] != held) neg.push_back(k.neg[i]);
        const float tau = choose_threshold(pos, neg);
        for (std::size_t i = 0; i < k.pos.size(); ++i)
            if (k.pos_performer[i] == held) c.add(k.pos[i] <= tau, true);
        for (std::size_t i = 0; i < k.held_neg.size(); ++i)
            if (k.held_neg_performer[i] == held) c.add(k.held_neg[i] <= tau, false);
        if (mirror_negatives)
            for (std::size_t i = 0; i < k.held_mirror.size(); ++i)
                if (k.pos_performer[i] == held) c.add(k.held_mirror[i] <= tau, false);
    }
    return c;
}

// What a column candidate is learned from: the job's clips and what Run() found of them.
struct ColumnContext {
    std::span<const LearnClip> examples, negatives;
    const std::set<std::string>& performers;
    const std::vector<std::string>& neg_performer;  // whose each negative (and mirror image) is
    bool apart = false;                             // the mirror images are negatives
    int warp = kSpecTemplateWarp;
    float gray_delta = 0;
    std::function<std::vector<TemplateColumn>(PatternFeatures, const std::function<bool(const LearnClip&)>&)>
        averaged;  // LearnTemplateJob::averaged_over
};

// The candidate specifying only the features that separate in `every`'s set (an
// every-feature candidate, measured), learned and measured as every candidate is; none when
// the subset is every feature the template specifies (or none).
std::optional<Candidate> column_candidate(const Candidate& every, const ColumnContext& c) {
    const PatternFeatures set = every.choice.features;
    auto without = [&](const std::string& held) {
        return c.averaged(set, [&](const LearnClip& e) { return e.performer != held; });
    };
    ColumnEvidence evidence;
    evidence.features = set;
    for (const std::string& held : c.performers) {
        const MotionTemplate t = finished_template(without(held), set, std::nullopt, c.gray_delta, c.warp);
        for (const LearnClip& e : c.examples)
            if (e.performer == held) evidence.examples.push_back(mismatches_along_match(t, sequence(e, set)));
    }
    for (const LearnClip& n : c.negatives)
        evidence.negatives.push_back(mismatches_along_match(every.final, sequence(n, set)));
    if (c.apart)
        for (const LearnClip& e : c.examples)
            evidence.negatives.push_back(mismatches_along_match(every.final, mirrored_sequence(e, set)));
    PatternCode specified = 0;
    for (const auto& row : every.final.quantized)
        for (int f = 0; f < feature_count(set); ++f)
            if (row[f] != kGrayQuantized) specified |= PatternCode{1} << f;
    const PatternCode columns = choose_columns(evidence);
    if (columns == 0 || columns == specified) return std::nullopt;
    Candidate k;
    k.choice = {set, std::nullopt, columns};
    for (const std::string& held : c.performers) {
        const MotionTemplate t = subset_template(without(held), set, columns, c.gray_delta, c.warp);
        for (const LearnClip& e : c.examples)
            if (e.performer == held)
                k.pos.push_back(min_distance(t, sequence(e, set))), k.pos_performer.push_back(held);
        for (const LearnClip& n : c.negatives)
            if (n.performer == held)
                k.held_neg.push_back(min_distance(t, sequence(n, set))), k.held_neg_performer.push_back(held);
        for (const LearnClip& e : c.examples)
            if (e.performer == held) k.held_mirror.push_back(min_distance(t, mirrored_sequence(e, set)));
    }
    k.final =
        subset_template(c.averaged(set, [](const LearnClip&) { return true; }), set, columns, c.gray_delta, c.warp);
    for (const LearnClip& n : c.negatives) k.neg.push_back(min_distance(k.final, sequence(n, set)));
    if (c.apart)
        for (const LearnClip& e : c.examples) k.neg.push_back(min_distance(k.final, mirrored_sequence(e, set)));
    k.threshold = widest_gap_threshold(k.pos, k.neg);  // measured: the cut by fewest wrong, then the gap
    k.at_threshold = tally(k.pos, k.neg, k.threshold);
    k.held_out = held_out_counts(k, c.performers, c.neg_performer, c.apart);
    return k;
}

// The features a column candidate specifies, by name.
std::string column_note(const Candidate& k) {
    if (!k.choice.columns) return {};
    std::string names;
    for (int f = 0; f < feature_count(k.choice.features); ++f)
        if (k.choice.columns >> f & 1)
            names += fmt::format("{}{}", names.empty() ? "" : " ", pattern_feature_name(k.choice.features, f));
    return fmt::format("; columns: {}", names);
}

}  // namespace

float median(std::vector<float> v) {
    assert(!v.empty());
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2]);
}

bool differs_from_mirror_image(const std::vector<float>& mirror_images, const std::vector<float>& left_out) {
    if (mirror_images.empty() || left_out.empty()) return false;
    const float m = median(mirror_images);
    return m > kMirrorApartAtLeast && m > kMirrorApart * median(left_out);
}

std::string TemplateChoice::name() const {
    if (columns) return fmt::format("{}c{}", feature_count(features), std::popcount(columns));
    return std::to_string(feature_count(features)) +
           (region ? std::string(1, kSetNames[static_cast<int>(*region)][0]) : std::string());
}

std::span<const PatternCode> columns_in(const ClipColumns& c, PatternFeatures set) {
    const auto i = static_cast<std::size_t>(set);
    return i < c.size() ? std::span<const PatternCode>(c[i]) : std::span<const PatternCode>();
}

std::vector<PatternFeatures> learning_sets(std::optional<PatternFeatures> named) {
    if (named) return {*named};
    return {std::begin(kCandidateFeatures), std::end(kCandidateFeatures)};
}

ClipColumns clip_columns(const ClipFeatures& clip, std::span<const PatternFeatures> sets) {
    ClipColumns out;
    for (const PatternFeatures s : sets) {
        out.resize(std::max(out.size(), static_cast<std::size_t>(s) + 1));
        out[static_cast<std::size_t>(s)] = template_columns(clip, s);
    }
    return out;
}

std::vector<PatternFeatures> candidate_features(std::span<const LearnClip> examples,
                                                std::span<const LearnClip> negatives,
                                                const LearnChoiceOptions& options) {
    std::vector<PatternFeatures> out;
    for (const PatternFeatures set : kCandidateFeatures) {
        if (options.features && set != *options.features) continue;
        auto has = [&](const LearnClip& c) { return !columns_in(*c.columns, set).empty(); };
        if (std::all_of(examples.begin(), examples.end(), has) && std::all_of(negatives.begin(), negatives.end(), has))
            out.push_back(set);
    }
    return out;
}

Pattern learn_template(const std::string& name, const std::vector<std::vector<PatternCode>>& examples,
                       const std::vector<std::vector<PatternCode>>& negatives, PatternFeatures set) {
    const auto at = static_cast<std::size_t>(set);
    std::vector<ClipColumns> columns;
    for (const auto* list : {&examples, &negatives})
        for (const auto& e : *list) columns.emplace_back(at + 1)[at] = e;
    std::vector<LearnClip> ex, neg;
    for (std::size_t i = 0; i < columns.size(); ++i) (i < examples.size() ? ex : neg).push_back({&columns[i], ""});
    Pattern p;
    LearnTemplateJob job;
    job.name = name;
    job.examples = ex;
    job.negatives = neg;
    job.options.features = set;
    job.pattern = &p;
    job.Run();
    return p;
}

std::vector<TemplateColumn> LearnTemplateJob::averaged_over(std::span<const LearnClip> clips, PatternFeatures set,
                                                            const std::function<bool(const LearnClip&)>& keep) const {
    std::vector<Sequence> train;
    std::vector<const void*> key;
    for (const LearnClip& e : clips)
        if (keep(e)) train.push_back(sequence(e, set)), key.push_back(e.columns);
    auto compute = [&] { return averaged_columns(train, set, options.iterations); };
    if (!averaged) return compute();
    return averaged->get({set, options.iterations, key}, compute);
}

bool LearnTemplateJob::Validate() const {
    auto set = [](const LearnClip& c) { return c.columns != nullptr; };
    return pattern != nullptr && !examples.empty() && std::all_of(examples.begin(), examples.end(), set) &&
           std::all_of(negatives.begin(), negatives.end(), set);
}

void LearnTemplateJob::Run() const {
    assert(Validate());
    const std::vector<PatternFeatures> candidates = candidate_features(examples, negatives, options);
    if (candidates.empty())
        throw InputError(options.features ? fmt::format("learn: not every example and negative has columns in {}",
                                                        feature_set_name(*options.features))
                                          : "learn: no feature set that every example and negative has columns in");
    LearnChoice local;
    LearnChoice& out = choice ? *choice : local;
    std::set<std::string> performers;
    for (const LearnClip& e : examples)
        if (!e.performer.empty()) performers.insert(e.performer);
    out.performers = performers.size();
    if (performers.size() < 2) {
        *pattern = learn_one_performer(*this, candidates, out);
        return;
    }
    // Every candidate's distances, each performer left out in turn. Without negatives
    // every set with every feature (or the region given): what tells them apart is made
    // from the examples (examples_alone_choice.hpp).
    std::vector<std::optional<FeatureSet>> regions = candidate_regions(options);
    const std::vector<PatternFeatures> sets = candidates;
    const PatternFeatures widest = widest_set(candidates);
    if (negatives.empty()) regions.resize(1);
    const int warp = learned_template_warp(!negatives.empty());
    // Whether a performer left out can be measured on negatives of its own.
    const bool measured = performers.size() >= kMeasuredPerformers &&
                          std::any_of(negatives.begin(), negatives.end(),
                                      [&](const LearnClip& n) { return performers.count(n.performer) > 0; });
    std::vector<Candidate> all;
    for (const PatternFeatures set : sets)
        for (const auto& region : regions) all.emplace_back().choice = {set, region};
    for (const std::string& held : performers) {
        std::size_t c = 0;
        for (const PatternFeatures set : sets) {
            const std::vector<TemplateColumn> averaged =
                averaged_over(examples, set, [&](const LearnClip& e) { return e.performer != held; });
            for (const auto& region : regions) {
                Candidate& k = all[c++];
                const MotionTemplate t = finished_template(averaged, set, region, options.gray_delta, warp);
                for (const LearnClip& e : examples)
                    if (e.performer == held)
                        k.pos.push_back(min_distance(t, sequence(e, set))), k.pos_performer.push_back(held);
                if (measured) {
                    for (const LearnClip& n : negatives)
                        if (n.performer == held)
                            k.held_neg.push_back(min_distance(t, sequence(n, set))),
                                k.held_neg_performer.push_back(held);
                    for (const LearnClip& e : examples)
                        if (e.performer == held) k.held_mirror.push_back(min_distance(t, mirrored_sequence(e, set)));
                }
            }
        }
    }
    // The template each candidate would be, from every example, and how near the negatives
    // and the examples' mirror images come to it: a false hit is a distance to the template
    // in use.
    {
        std::size_t c = 0;
        for (const PatternFeatures set : sets) {
            const std::vector<TemplateColumn> averaged =
                averaged_over(examples, set, [](const LearnClip&) { return true; });
            for (const auto& region : regions) {
                Candidate& k = all[c++];
                k.final = finished_template(averaged, set, region, options.gray_delta, warp);
                for (const LearnClip& n : negatives) k.neg.push_back(min_distance(k.final, sequence(n, set)));
                for (const LearnClip& e : examples) {
                    k.mirror.push_back(min_distance(k.final, mirrored_sequence(e, set)));
                    if (!negatives.empty()) continue;
                    auto nearest_of = [&](const std::vector<Sequence>& poses) {
                        float nearest = std::numeric_limits<float>::infinity();
                        for (const Sequence& pose : poses) nearest = std::min(nearest, min_distance(k.final, pose));
                        return nearest;
                    };
                    k.still.push_back(nearest_of(held_still_poses(columns_in(*e.columns, set))));
                    k.at_rest.push_back(nearest_of(at_rest_poses(columns_in(*e.columns, set), set)));
                    if (const Sequence w = walked_sequence(columns_in(*e.columns, set), set); !w.empty())
                        k.walked.push_back(min_distance(k.final, w));
                }
            }
        }
    }
    // Whether the motion is not its own mirror image, judged in the widest set.
    const Candidate& judge = *std::find_if(all.begin(), all.end(), [&](const Candidate& k) {
        return k.choice.features == widest && k.choice.region == regions.front();
    });
    const bool apart = differs_from_mirror_image(judge.mirror, judge.pos);
    out.mirror_negatives = apart;
    const std::string mirror_note =
        apart ? fmt::format(
                    "; the examples' mirror images as negatives (median distance {:.3f} against {:.3f} left "
                    "out, in the {})",
                    median(judge.mirror), median(judge.pos), feature_count(widest))
              : std::string();
    const Candidate* best = nullptr;
    std::optional<Candidate> column;  // the features that separate (with negatives)
    if (negatives.empty()) {
        // Each list over the same examples in the same order as `pos`: the performers' in turn
        // (an example without a performer is never left out, so it has no `pos`).
        std::vector<ExamplesAloneCandidate> made;
        for (const Candidate& k : all) {
            ExamplesAloneCandidate& m = made.emplace_back();
            m.set = k.choice.features, m.left_out = k.pos;
            for (const std::string& held : performers)
                for (std::size_t i = 0; i < examples.size(); ++i) {
                    if (examples[i].performer != held) continue;
                    m.mirror.push_back(k.mirror[i]), m.still.push_back(k.still[i]), m.at_rest.push_back(k.at_rest[i]);
                    if (!k.walked.empty()) m.walked.push_back(k.walked[i]);
                }
            for (const auto& column : k.final.quantized)
                for (int f = 0; f < feature_count(k.final.features); ++f) m.specified += column[f] != kGrayQuantized;
            m.travelling = travelling_share(k.final);
        }
        const ExamplesAloneChoice chosen = choose_examples_alone(made, rule_set(candidates, false), widest, apart);
        Candidate& k = all[chosen.chosen];
        k.threshold = chosen.threshold;
        best = &k;
        out.why = fmt::format(
            "{} by the rule for examples alone{}; threshold {:.3f} from {} performers' examples, each measured against "
            "a template learned without its performer (largest {:.3f}), {}{}",
            best->choice.name(), chosen.why.empty() ? "" : " (" + chosen.why + ")", best->threshold, performers.size(),
            *std::max_element(best->pos.begin(), best->pos.end()),
            chosen.exact    ? std::string("below the examples at rest")
            : chosen.walked ? std::string("below the examples walked and at rest")
                            : fmt::format("kept within {:.2f}-{:.2f} and below the examples held still",
                                          kExamplesOnlyThresholds.lo, kExamplesOnlyThresholds.hi),
            mirror_note);
    } else {
        std::vector<std::string> neg_performer;  // whose each of a candidate's `neg` is
        for (const LearnClip& n : negatives) neg_performer.push_back(n.performer);
        if (apart)
            for (const LearnClip& e : examples) neg_performer.push_back(e.performer);
        // With two performers, of the F1-best cut and those a clip from it the one with the
        // most room (two_performer_choice.hpp); every candidate is then judged at that cut.
        const bool two = performers.size() < kMeasuredPerformers;
        for (Candidate& k : all) {
            if (apart) k.neg.insert(k.neg.end(), k.mirror.begin(), k.mirror.end());
            // Measured (kMeasuredPerformers), the cut is judged as the candidates are: the
            // fewest clips wrong, then the widest gap (threshold_gap.hpp).
            k.threshold = measured ? widest_gap_threshold(k.pos, k.neg)
                          : two    ? two_performer_threshold(k.pos, k.neg)
                                   : choose_threshold(k.pos, k.neg);
            k.at_threshold = tally(k.pos, k.neg, k.threshold);
            if (measured) k.held_out = held_out_counts(k, performers, neg_performer, apart);
        }
        // Every candidate is judged as it would be written: the examples' left-out
        // distances and the negatives' against the template in use, at the threshold cut
        // over every performer. What a performer left out gets at the inner cuts (measured)
        // is noisier (each cut from one performer fewer) and compares a threshold that is
        // never written; it chooses the kind (pattern_kind_choice.hpp), not the set
        // (docs/design.md, "Set and region by the pattern written").
        auto score = [](const Candidate& k) { return counts_of(k.at_threshold); };
        auto errors = [](const Counts& c) { return c.fp + c.fn; };
        // Of every feature of a set, the higher F1 wins (a tie keeps the earlier set). Where
        // what a performer left out gets is measured (kMeasuredPerformers), the fewest clips
        // wrong win and, of those, the widest gap around the threshold (threshold_gap.hpp): a
        // performer never seen shifts every distance, and the widest gap takes the largest
        // shift. A region replaces it only with kRegionMarginClips fewer wrong.
        auto gap_of = [](const Candidate& k) { return threshold_gap(k.pos, k.neg, k.threshold); };
        auto better_every = [&](const Candidate& k, const Candidate& than) {
            if (!measured) return score(k).f1() > score(than).f1();
            return widest_gap_first(errors(score(k)), gap_of(k), errors(score(than)), gap_of(than));
        };
        for (const Candidate& k : all)
            if (!k.choice.region && (!best || better_every(k, *best))) best = &k;
        if (!best) best = &all.front();  // a region was given
        const Candidate* every = best;
        const long all_errors = errors(score(*best));
        // Measured, a region must also leave no narrower gap than every feature's, and of
        // such regions the fewest wrong, then the widest gap, win: what every candidate is
        // judged by there.
        double region_f1 = -1;
        for (const Candidate& k : all) {
            if (!k.choice.region || errors(score(k)) + kRegionMarginClips > all_errors) continue;
            if (!measured) {
                if (score(k).f1() > region_f1) best = &k, region_f1 = score(k).f1();
            } else if (gap_of(k) >= gap_of(*every) &&
                       (best == every ||
                        widest_gap_first(errors(score(k)), gap_of(k), errors(score(*best)), gap_of(*best)))) {
                best = &k;
            }
        }
        // The features that separate, in the every-feature winner's set: they replace the
        // choice when they get no more clips wrong (of two patterns that do equally well, the
        // one that specifies less has fewer entries a performer never seen can break). Only
        // where what a performer left out gets is measured (kMeasuredPerformers): the
        // evidence of which entries a performer never seen breaks is the left-out
        // performers', and with two each is measured against one other performer's takes.
        if (options.choose_region && measured && every->choice.region == std::nullopt) {
            ColumnContext context{examples,
                                  negatives,
                                  performers,
                                  neg_performer,
                                  apart,
                                  warp,
                                  options.gray_delta,
                                  [&](PatternFeatures set, const std::function<bool(const LearnClip&)>& keep) {
                                      return averaged_over(examples, set, keep);
                                  }};
            column = column_candidate(*every, context);
            // And no narrower gap: fewer entries also bring the nearest negatives nearer, and
            // a subset whose threshold is squeezed loses a performer never seen that the
            // wider gap kept.
            if (column && errors(score(*column)) <= errors(score(*best)) && gap_of(*column) >= gap_of(*best))
                best = &*column;
        }
        const std::string others = score_list(all, best->choice, score);
        out.why = fmt::format(
            "{}: each of {} performers left out in turn, F1 {:.3f} on their examples (and the negatives) at threshold "
            "{:.3f}{}{}{}{}",
            best->choice.name(), performers.size(), score(*best).f1(), best->threshold,
            others.empty() ? "" : " (" + others + ")",
            measured
                ? fmt::format("; gap {:.4f} around the threshold (fewest wrong, then the widest gap); F1 {:.3f} for a "
                              "performer left out, the threshold cut without it",
                              gap_of(*best), best->held_out.f1())
            : two ? fmt::format("; of the F1-best cut and those {} clip from it, the one with the most room",
                                kTwoPerformerCutClipsMoved)
                  : std::string(),
            column_note(*best), mirror_note);
        if (measured) out.held_out = best->held_out;
    }
    out.chosen = best->choice;
    MotionTemplate t = best->final;
    t.threshold = best->threshold;
    t.example_distances = best->pos;
    set_durations(t, examples);
    *pattern = Pattern{name, std::move(t), {}, false};
}

}  // namespace kinedex
