#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "convert.hpp"
#include "kinedex/core/offline/atomic_file.hpp"
#include "kinedex/core/offline/clip_features.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/pattern_kind_choice.hpp"
#include "kinedex/core/offline/segment_pattern_learning.hpp"
#include "kinedex/core/offline/text.hpp"

namespace py = pybind11;

namespace kinedex::python {

namespace {

const char* kind_of(const Pattern& p) {
    return p.motion_template() ? "template" : "segments";
}

Pattern learn_template_from(const std::string& name, const std::vector<ClipFeatures>& ex,
                            const std::vector<ClipFeatures>& neg, const std::string& features, const std::string& set,
                            const std::vector<std::string>& performers,
                            const std::vector<std::string>& negative_performers, bool choose_kind) {
    // As kinedex learn: every candidate set's columns, the choice core's.
    const std::optional<PatternFeatures> named = features == "auto" ? std::nullopt : parse_pattern_features(features);
    if (features != "auto" && !named)
        throw py::value_error(
            "no pattern features '" + features +
            "' (auto, relational31, templates39, directional51, gestures20, gait11, gait12 or gestures22)");
    const std::vector<PatternFeatures> sets = learning_sets(named);
    std::vector<ClipColumns> ec, nc;
    for (const auto& c : ex) ec.push_back(clip_columns(c, sets));
    for (const auto& c : neg) nc.push_back(clip_columns(c, sets));
    std::vector<LearnClip> e, n;
    for (std::size_t i = 0; i < ec.size(); ++i)
        e.push_back({&ec[i], performers.empty() ? "" : performers[i], ex[i].codes(), ex[i].motion.poses.fps});
    for (std::size_t i = 0; i < nc.size(); ++i)
        n.push_back({&nc[i], negative_performers.empty() ? "" : negative_performers[i], neg[i].codes(),
                     neg[i].motion.poses.fps});
    // As kinedex learn: the same job (the kind chosen only with kind "auto").
    Pattern p;
    LearnPatternJob job;
    job.name = name;
    job.examples = e;
    job.negatives = n;
    job.options.features = named;
    job.options.choose_region = set == "auto";
    if (set != "auto" && set != "all") job.options.region = set_named(set), job.segment_sets = {set_named(set)};
    job.choose_kind = choose_kind;
    job.pattern = &p;
    job.Run();
    return p;
}

Pattern learn(const std::string& name, const std::vector<std::string>& examples,
              const std::vector<std::string>& negatives, const std::string& kind, const std::string& features,
              const std::string& set, const std::vector<std::string>& performers,
              const std::vector<std::string>& negative_performers) {
    if (examples.empty()) throw py::value_error("learn needs at least one example clip");
    if (!performers.empty() && performers.size() != examples.size())
        throw py::value_error("performers: one per example clip");
    if (!negative_performers.empty() && negative_performers.size() != negatives.size())
        throw py::value_error("negative_performers: one per negative clip");
    std::vector<ClipFeatures> ex, neg;
    for (const auto& c : examples) ex.push_back(clip_features(c, {}));
    for (const auto& c : negatives) neg.push_back(clip_features(c, {}));
    Pattern p;
    if (kind == "template" || kind == "auto") {
        p = learn_template_from(name, ex, neg, features, set, performers, negative_performers, kind == "auto");
    } else if (kind == "segments") {
        const FeatureSet s = set_named(set == "all" || set == "auto" ? "lower" : set);
        std::vector<std::vector<FrameCodes>> e, n;
        for (const auto& c : ex) e.emplace_back(c.codes().begin(), c.codes().end());
        for (const auto& c : neg) n.emplace_back(c.codes().begin(), c.codes().end());
        SegmentLearning learning;
        p = Pattern{
            name,
            learn_segment_pattern(e, n, ex[0].motion.poses.fps, s, full_mask(s), QueryMode::adaptive, 2.0, learning),
            {},
            false};
    } else {
        throw py::value_error("no pattern kind '" + kind + "' (auto, template or segments)");
    }
    p.examples = examples;
    return p;
}

}  // namespace

void bind_patterns(py::module_& m) {
    py::class_<Pattern>(m, "Pattern", "A motion template or a segment pattern, as in pattern files (docs/patterns.md).")
        .def_readonly("name", &Pattern::name, "The pattern's name (what a trigger says).")
        .def_property_readonly("kind", &kind_of, "template or segments.")
        .def_property_readonly(
            "feature_set",
            [](const Pattern& p) {
                return p.motion_template() ? std::string(feature_set_name(p.motion_template()->features))
                                           : std::string(kSetNames[static_cast<int>(p.segment_pattern()->set)]);
            },
            "A template's feature set (relational31, templates39, directional51, gestures20, gait11, gait12, "
            "gestures22), or a "
            "segment "
            "pattern's "
            "(lower, "
            "upper, mixed).")
        .def_property_readonly(
            "threshold",
            [](const Pattern& p) -> std::optional<float> {
                if (const MotionTemplate* t = p.motion_template()) return t->threshold;
                return std::nullopt;
            },
            "A template's threshold on the MT distance (None for a segment pattern).")
        .def_property_readonly(
            "columns",
            [](const Pattern& p) {
                return p.motion_template() ? p.motion_template()->columns()
                                           : static_cast<int>(p.segment_pattern()->values.size());
            },
            "A template's columns (30 a second), or a segment pattern's elements.")
        .def_readonly("examples", &Pattern::examples, "The clips it was learned from.")
        .def_readonly("mirrored", &Pattern::mirrored, "Whether it is another pattern's mirror image.")
        .def(
            "save", [](const Pattern& p, const std::string& path) { write_file_atomic(path, pattern_to_json(p)); },
            py::arg("path"), "Writes the pattern file (atomically), as `kinedex learn -o` does.")
        .def("__repr__", [](const Pattern& p) {
            std::string text = "<kinedex.Pattern '" + p.name + "' " + kind_of(p);
            if (const MotionTemplate* t = p.motion_template())
                text += " " + std::string(feature_set_name(t->features)) + ", " + std::to_string(t->columns()) +
                        " columns, threshold " + std::to_string(t->threshold);
            return text + ">";
        });
    m.def(
        "load_pattern", [](const std::string& path) { return pattern_from_json(path, read_file(path)); },
        py::arg("path"), "Reads a pattern file (refused, naming the field, when damaged).");
    m.def("learn", &learn, py::arg("name"), py::arg("examples"), py::arg("negatives") = std::vector<std::string>{},
          py::arg("kind") = "template", py::arg("features") = "auto", py::arg("set") = "auto",
          py::arg("performers") = std::vector<std::string>{},
          py::arg("negative_performers") = std::vector<std::string>{},
          "Learns a pattern from example clips (FILE or FILE@START:END), with negatives for its threshold, as "
          "kinedex learn does: with performers (one per example) the set, region and threshold are chosen leaving "
          "each performer out in turn, and with kind='auto' the kind too, a template or a segment pattern "
          "(docs/patterns.md).");
}

}  // namespace kinedex::python
