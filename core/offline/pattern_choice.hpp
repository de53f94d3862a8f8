// Learning a motion template as every front end does it (`kinedex learn`, `kinedex eval`,
// the live page's Learn, `kinedex.learn` in Python): the feature set, the body region and
// the threshold chosen from the examples themselves (docs/patterns.md, "How learn chooses").
// With examples of several performers, each performer is left out in turn: a template
// learned from the others is measured on the left-out performer's examples (and the
// negatives), and the choice and the threshold are what holds for a performer left out.
// With one performer, a stated rule.
#pragma once
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kinedex/core/offline/clip_features.hpp"
#include "kinedex/core/offline/eval_counts.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/template_cache.hpp"
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex {

// The feature sets a template may be learned in, in order of preference: of two that do
// equally well, the earlier is kept. A new set is one more entry here.
inline constexpr PatternFeatures kCandidateFeatures[] = {PatternFeatures::relational31,  PatternFeatures::templates39,
                                                         PatternFeatures::directional51, PatternFeatures::gestures20,
                                                         PatternFeatures::gait11,        PatternFeatures::gait12,
                                                         PatternFeatures::gestures22};

// One clip's template columns (decimated codes) per feature set, at index
// static_cast<int>(set); a set's entry missing or empty when not computed.
using ClipColumns = std::vector<std::vector<PatternCode>>;

// An example or a negative: its columns, and who performed it (empty: not known; such an
// example is never left out, and does not count as a performer).
struct LearnClip {
    const ClipColumns* columns = nullptr;  // outlives the job
    std::string performer;
    // Every frame's 31 features at the clip's rate, for a segment pattern (empty: the clip
    // gives templates only; pattern_kind_choice.hpp). Outlives the job.
    std::span<const FrameCodes> codes = {};
    double fps = 0;
};

// What a template is learned over: a feature set, and every feature of it or one region's.
struct TemplateChoice {
    PatternFeatures features = PatternFeatures::relational31;
    std::optional<FeatureSet> region;
    // Not 0: the features specified, chosen by what separates the examples from the
    // negatives (column_choice.hpp), the others gray; no region then.
    PatternCode columns = 0;
    // The set's feature count, with a region's initial: "31", "39u"; with columns chosen,
    // "c" and how many: "20c6".
    std::string name() const;
    bool operator==(const TemplateChoice&) const = default;
};

struct LearnChoiceOptions {
    float gray_delta = LearnOptions{}.gray_delta;
    int iterations = LearnOptions{}.iterations;
    // A set given: only it. Otherwise every set of kCandidateFeatures that every clip has
    // columns in.
    std::optional<PatternFeatures> features;
    // Whether the region is chosen (every feature, the lower or the upper body, or the
    // features that separate: column_choice.hpp); if not, `region` (none: every feature).
    bool choose_region = true;
    std::optional<FeatureSet> region;
};

// The fewest performers among the examples for LearnChoice::held_out to be measured (and
// the kind chosen by it): with two, each performer left out is
// measured against a pattern learned from one, which tells how one performer's takes carry
// over, not how a pattern of several does.
inline constexpr std::size_t kMeasuredPerformers = 3;

// What was chosen, and why in one line.
struct LearnChoice {
    TemplateChoice chosen;
    std::size_t performers = 0;     // distinct performers among the examples
    bool mirror_negatives = false;  // the examples' mirror images were negatives
    std::string why;
    // Several performers and negatives of theirs: each performer left out in turn, the
    // chosen template learned from the others' examples (its threshold from their
    // distances and negatives) against the left-out performer's examples and negatives,
    // summed over the performers: what a performer never seen would get. What
    // pattern_kind_choice.hpp compares kinds by (not what the set and region are chosen by:
    // the pattern written, docs/patterns.md).
    std::optional<Counts> held_out;
};

// A motion is not its own mirror image (a left turn, a raise of the right hand) when its
// examples' mirror images (left and right exchanged, mirror.hpp) lie, in the median, more
// than kMirrorApart times as far from the template as its examples of a performer left out
// do (one performer: each example left out), and farther than kMirrorApartAtLeast: one
// performer's takes of a squat agree to a distance near 0, and their mirror images, a
// hair farther, are still a squat (half the smallest threshold from examples alone). Then
// the mirror images are negatives: a pattern of a left turn rejects a right turn without
// being shown one (docs/patterns.md, "Mirror images").
inline constexpr float kMirrorApart = 2.0f;
inline constexpr float kMirrorApartAtLeast = 0.02f;
bool differs_from_mirror_image(const std::vector<float>& mirror_images, const std::vector<float>& left_out);
// The median of distances (of an even count, the mean of the middle two); not empty.
float median(std::vector<float> distances);

// The learning job. Inputs: the pattern's name, its examples and negatives, the options;
// outputs (caller-owned): the pattern, and optionally what was chosen.
struct LearnTemplateJob {
    std::string name;
    std::span<const LearnClip> examples, negatives;
    LearnChoiceOptions options;
    // Optional: templates averaged by other jobs over the same clips (which then outlive
    // the store), reused; the pattern is the same with or without it.
    AveragedTemplates* averaged = nullptr;
    Pattern* pattern = nullptr;
    LearnChoice* choice = nullptr;

    // Examples given, every clip's columns set, an output to write.
    bool Validate() const;
    // Throws InputError when no example has columns in a candidate set.
    void Run() const;

private:
    std::vector<TemplateColumn> averaged_over(std::span<const LearnClip> clips, PatternFeatures set,
                                              const std::function<bool(const LearnClip&)>& keep) const;
};

// The job for examples and negatives of one performer in one set (the live page's
// recordings): the same pattern as LearnTemplateJob learns from them.
Pattern learn_template(const std::string& name, const std::vector<std::vector<PatternCode>>& examples,
                       const std::vector<std::vector<PatternCode>>& negatives, PatternFeatures set);

// The candidate sets of a job's clips and options: those of kCandidateFeatures (or the one
// given) that every clip has columns in.
std::vector<PatternFeatures> candidate_features(std::span<const LearnClip> examples,
                                                std::span<const LearnClip> negatives,
                                                const LearnChoiceOptions& options);

// The sets a clip's columns are wanted in for learning: the one named, or every candidate.
std::vector<PatternFeatures> learning_sets(std::optional<PatternFeatures> named);
// A clip's columns in each of `sets` (the others empty), as learning reads them.
ClipColumns clip_columns(const ClipFeatures& clip, std::span<const PatternFeatures> sets);

// The clip's columns in one set (empty when not computed).
std::span<const PatternCode> columns_in(const ClipColumns& c, PatternFeatures set);

}  // namespace kinedex
