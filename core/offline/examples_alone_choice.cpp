#include "kinedex/core/offline/examples_alone_choice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "kinedex/core/offline/motion_features.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"

namespace kinedex {
namespace {

double f1_at(const std::vector<float>& pos, const std::vector<float>& neg, float tau) {
    const auto tp = std::count_if(pos.begin(), pos.end(), [&](float d) { return d <= tau; });
    const auto fp = std::count_if(neg.begin(), neg.end(), [&](float d) { return d <= tau; });
    const auto fn = static_cast<long>(pos.size()) - tp;
    return 2.0 * static_cast<double>(tp) / std::max(1.0, 2.0 * static_cast<double>(tp) + fp + fn);
}

// A left-out example the template cannot reach at all (slower or faster than its warp
// allows) says nothing of how near the template's features come: only the others count.
std::vector<float> reached(const std::vector<float>& left_out) {
    std::vector<float> out;
    for (float d : left_out)
        if (std::isfinite(d)) out.push_back(d);
    return out;
}

// How far the held-still poses lie from the template, relative to the left-out examples (an
// unreached one counts as far); a ratio that is not a number (both medians unreached) ranks
// lowest, so that it never stands in the way of a set compared after it.
float still_ratio(const ExamplesAloneCandidate& k) {
    const float r = (median(k.still) + kExactMatchDistance) / (median(k.left_out) + kExactMatchDistance);
    return std::isnan(r) ? 0 : r;
}

bool tells_from_still(const ExamplesAloneCandidate& k) {
    return differs_from_mirror_image(k.still, reached(k.left_out));
}

// Half the distance of the nearest finite one of `distances` (infinity when none is).
float half_the_nearest(const std::vector<float>& distances) {
    float nearest = std::numeric_limits<float>::infinity();
    for (float d : distances)
        if (std::isfinite(d)) nearest = std::min(nearest, d);
    return 0.5f * nearest;
}

// Just below the nearest finite one of `distances` (infinity when none is).
float below_the_nearest(const std::vector<float>& distances) {
    const float nearest = 2 * half_the_nearest(distances);
    return std::isfinite(nearest) ? std::nextafter(nearest, 0.0f) : nearest;
}

float threshold_of(const ExamplesAloneCandidate& k, bool mirror_negatives, bool rule_set) {
    std::vector<float> made = k.still;  // the clips made from the examples that are not the motion
    if (mirror_negatives) made.insert(made.end(), k.mirror.begin(), k.mirror.end());
    float tau = std::min(examples_only_threshold(k.left_out), choose_threshold(k.left_out, made));
    tau = std::min(tau, rule_set ? below_the_nearest(made) : half_the_nearest(made));
    if (mirror_negatives) tau = std::min(tau, choose_threshold(k.left_out, k.mirror));
    return tau;
}

// The examples are a gait in the set's template, and their walked images lie apart from it:
// the template requires how the feet carry the body, not only where it goes.
bool tells_from_walked(const ExamplesAloneCandidate& k) {
    return !k.walked.empty() && k.travelling >= kGaitTravellingShare && median(k.walked) > kMirrorApartAtLeast;
}

// How far the walked images lie from the template, relative to the left-out examples (as
// still_ratio).
float walked_ratio(const ExamplesAloneCandidate& k) {
    const float r = (median(k.walked) + kExactMatchDistance) / (median(k.left_out) + kExactMatchDistance);
    return std::isnan(r) ? 0 : r;
}

// The threshold of a set chosen for telling a gait from itself walked: the F1-best cut
// between the left-out distances and the walked images and poses at rest (and mirror
// images), at most halfway to the nearest of them and the cut against the mirror images.
float walked_threshold(const ExamplesAloneCandidate& k, bool mirror_negatives) {
    std::vector<float> made = k.walked;
    made.insert(made.end(), k.at_rest.begin(), k.at_rest.end());
    if (mirror_negatives) made.insert(made.end(), k.mirror.begin(), k.mirror.end());
    float tau = std::min(choose_threshold(k.left_out, made), half_the_nearest(made));
    if (mirror_negatives) tau = std::min(tau, choose_threshold(k.left_out, k.mirror));
    return tau;
}

// Every left-out example the template reaches lies within kExactMatchDistance of it (and it
// reaches one), and it tells the examples from themselves at rest.
bool agrees_exactly(const ExamplesAloneCandidate& k) {
    const std::vector<float> near = reached(k.left_out);
    return !near.empty() && !k.at_rest.empty() &&
           std::all_of(near.begin(), near.end(), [](float d) { return d <= kExactMatchDistance; }) &&
           differs_from_mirror_image(k.at_rest, near);
}

// The threshold of a set whose examples agree exactly: halfway above the largest left-out
// distance, at most the F1-best cut against the poses at rest (and mirror images) and
// halfway to the nearest of them.
float exact_threshold(const ExamplesAloneCandidate& k, bool mirror_negatives) {
    std::vector<float> made = k.at_rest;
    if (mirror_negatives) made.insert(made.end(), k.mirror.begin(), k.mirror.end());
    float tau = std::min(choose_threshold(k.left_out, {}), choose_threshold(k.left_out, made));
    tau = std::min(tau, half_the_nearest(made));
    if (mirror_negatives) tau = std::min(tau, choose_threshold(k.left_out, k.mirror));
    return tau;
}

// Of the candidates `admitted` (by index), the one with the largest `key` (the first of
// equals); candidates.size() when none is admitted.
template <class Admitted, class Key>
std::size_t largest_admitted(std::span<const ExamplesAloneCandidate> candidates, Admitted&& admitted, Key&& key) {
    std::size_t best = candidates.size();
    for (std::size_t i = 0; i < candidates.size(); ++i)
        if (admitted(i) && (best == candidates.size() || key(candidates[i]) > key(candidates[best]))) best = i;
    return best;
}

}  // namespace

std::vector<std::vector<PatternCode>> at_rest_poses(std::span<const PatternCode> example, PatternFeatures set) {
    std::vector<std::vector<PatternCode>> out = held_still_poses(example);
    const PatternCode moving = motion_features(set);
    for (auto& pose : out)
        for (PatternCode& c : pose) c &= ~moving;
    return out;
}

float examples_only_threshold(const std::vector<float>& left_out) {
    return std::clamp(choose_threshold(left_out, {}), kExamplesOnlyThresholds.lo, kExamplesOnlyThresholds.hi);
}

std::vector<PatternCode> walked_sequence(std::span<const PatternCode> example, PatternFeatures set) {
    const PatternCode gait = gait_features(set);
    if (gait == 0) return {};
    std::vector<PatternCode> out(example.begin(), example.end());
    for (PatternCode& c : out) c &= ~gait;
    return out;
}

float travelling_share(const MotionTemplate& t) {
    const PatternCode travel = travel_features(t.features);
    if (t.quantized.empty() || travel == 0) return 0;
    std::size_t travelling = 0;
    for (const auto& column : t.quantized) {
        bool on = false;
        for (int f = 0; f < feature_count(t.features); ++f) on = on || ((travel >> f & 1) && column[f] == 1);
        travelling += on;
    }
    return static_cast<float>(travelling) / static_cast<float>(t.quantized.size());
}

std::vector<std::vector<PatternCode>> held_still_poses(std::span<const PatternCode> example) {
    std::vector<std::vector<PatternCode>> out;
    if (example.empty()) return out;
    for (const std::size_t at : {std::size_t{0}, example.size() / 2, example.size() - 1})
        out.emplace_back(example.size(), example[at]);
    return out;
}

ExamplesAloneChoice choose_examples_alone(std::span<const ExamplesAloneCandidate> candidates, PatternFeatures rule,
                                          PatternFeatures widest, bool mirror_negatives) {
    assert(!candidates.empty());
    for ([[maybe_unused]] const ExamplesAloneCandidate& k : candidates)
        assert(!k.left_out.empty() && k.still.size() == k.left_out.size() && k.mirror.size() == k.left_out.size() &&
               (k.at_rest.empty() || k.at_rest.size() == k.left_out.size()) &&
               (k.walked.empty() || k.walked.size() == k.left_out.size()));
    auto index_of = [&](PatternFeatures set) {
        for (std::size_t i = 0; i < candidates.size(); ++i)
            if (candidates[i].set == set) return i;
        return candidates.size();
    };
    std::size_t rule_at = index_of(rule);
    if (rule_at == candidates.size()) rule_at = 0;
    ExamplesAloneChoice out;
    out.chosen = rule_at;
    const ExamplesAloneCandidate& ruled = candidates[rule_at];
    if (!tells_from_still(ruled)) {
        const std::size_t best = largest_admitted(
            candidates, [&](std::size_t i) { return tells_from_still(candidates[i]); }, still_ratio);
        if (best != candidates.size()) {
            out.chosen = best;
            out.why = fmt::format(
                "the {} does not tell the examples from themselves held still (median {:.3f} against {:.3f} left out), "
                "the {} does best ({:.3f} against {:.3f})",
                feature_count(ruled.set), median(ruled.still), median(ruled.left_out),
                feature_count(candidates[best].set), median(candidates[best].still), median(candidates[best].left_out));
        } else {
            out.why =
                fmt::format("no set tells the examples from themselves held still (the {}: {:.3f} against {:.3f})",
                            feature_count(ruled.set), median(ruled.still), median(ruled.left_out));
        }
    }
    // The rule's set kept: a set that tells the examples from themselves held still
    // kClearlyFartherStill times as clearly replaces it.
    if (out.chosen == rule_at && tells_from_still(ruled)) {
        const std::size_t best = largest_admitted(
            candidates,
            [&](std::size_t i) {
                return i != rule_at && tells_from_still(candidates[i]) &&
                       still_ratio(candidates[i]) >= kClearlyFartherStill * still_ratio(ruled);
            },
            still_ratio);
        if (best != candidates.size()) {
            out.chosen = best;
            out.why = fmt::format(
                "the {} tells the examples from themselves held still {:.1f} times as clearly as the {} (held still "
                "{:.3f} against {:.3f} left out, the {}: {:.3f} against {:.3f})",
                feature_count(candidates[best].set), still_ratio(candidates[best]) / still_ratio(ruled),
                feature_count(ruled.set), median(candidates[best].still), median(candidates[best].left_out),
                feature_count(ruled.set), median(ruled.still), median(ruled.left_out));
        }
    }
    const std::size_t first = out.chosen;
    out.threshold = threshold_of(candidates[first], mirror_negatives, first == rule_at);
    if (mirror_negatives) {
        const std::vector<float> none;
        double best_f1 = f1_at(candidates[first].left_out, candidates[first].mirror, out.threshold);
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            const ExamplesAloneCandidate& k = candidates[i];
            if (i == first || !(tells_from_still(k) || (first == rule_at && k.set == widest))) continue;
            const float tau = threshold_of(k, mirror_negatives, i == rule_at);
            const double f1 = f1_at(k.left_out, k.mirror, tau);
            if (f1 > best_f1) best_f1 = f1, out.chosen = i, out.threshold = tau;
        }
        if (out.chosen != first)
            out.why += fmt::format("{}the {} tells them from their mirror images better (F1 {:.3f} against {:.3f})",
                                   out.why.empty() ? "" : "; ", feature_count(candidates[out.chosen].set), best_f1,
                                   f1_at(candidates[first].left_out, candidates[first].mirror,
                                         threshold_of(candidates[first], mirror_negatives, first == rule_at)));
    }
    // The examples walked: a gait's pattern in a set that cannot see the gait (the 39 has no
    // gait feature) fires on the same path walked; a set whose template requires the gait
    // tells them apart.
    if (!tells_from_walked(candidates[out.chosen])) {
        const std::size_t best = largest_admitted(
            candidates, [&](std::size_t i) { return tells_from_walked(candidates[i]); }, walked_ratio);
        if (best != candidates.size()) {
            const ExamplesAloneCandidate& k = candidates[best];
            out.why += fmt::format(
                "{}the examples are a gait (travelling in {:.0f} % of the template's columns) and the {} tells them "
                "from themselves walked (median {:.3f} against {:.3f} left out), the {} does not",
                out.why.empty() ? "" : "; ", 100 * k.travelling, feature_count(k.set), median(k.walked),
                median(k.left_out), feature_count(candidates[out.chosen].set));
            out.chosen = best;
            out.walked = true;
            out.threshold = walked_threshold(k, mirror_negatives);
        }
    }
    // The examples agreeing exactly: every performer left out is found at a distance near 0,
    // so a tight threshold loses none of them, and the tightness is what rejects other
    // motions. Of several such sets, the one whose template checks the most entries.
    const std::size_t exact = largest_admitted(
        candidates, [&](std::size_t i) { return agrees_exactly(candidates[i]); },
        [](const ExamplesAloneCandidate& k) { return k.specified; });
    if (exact != candidates.size()) {
        const ExamplesAloneCandidate& k = candidates[exact];
        const std::vector<float> near = reached(k.left_out);
        out.why += fmt::format(
            "{}every performer left out agrees exactly in the {} (largest {:.3f}, at rest {:.3f} in the median), "
            "threshold halfway above it",
            out.why.empty() ? "" : "; ", feature_count(k.set), *std::max_element(near.begin(), near.end()),
            median(k.at_rest));
        out.chosen = exact;
        out.exact = true;
        out.walked = false;
        out.threshold = exact_threshold(k, mirror_negatives);
    }
    return out;
}

}  // namespace kinedex
