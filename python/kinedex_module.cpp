// The Python module `kinedex`: a thin binding of the C++ library (core, stream, drivers).
// Every computation is the library's; this file only converts between its types and
// Python's (numpy arrays for per-frame data). docs/python.md shows it in use.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinedex/core/offline/atomic_file.hpp"
#include "kinedex/core/offline/clip_features.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/library_search.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/segment_pattern_learning.hpp"
#include "kinedex/core/offline/segmentation.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/core/runtime/joints.hpp"
#include "kinedex/core/runtime/template_features.hpp"
#include "kinedex/drivers/file_replay.hpp"
#include "kinedex/stream/pipeline.hpp"

namespace py = pybind11;
using namespace kinedex;

namespace {

// A motion read from a file, with what the features need (LoadedMotion) and its features.
struct PyMotion {
    LoadedMotion loaded;
    std::vector<FrameCodes> codes;
};

FeatureSet set_named(const std::string& name) {
    const auto set = parse_feature_set(name);
    if (!set) throw py::value_error("no feature set '" + name + "' (lower, upper or mixed)");
    return *set;
}

QueryMode mode_named(const std::string& name) {
    const auto mode = parse_query_mode(name);
    if (!mode) throw py::value_error("no query mode '" + name + "' (exact, fuzzy or adaptive)");
    return *mode;
}

// Every feature of the named set, or of all three ("all").
std::array<FeatureCode, kSetCount> masks_of(const std::string& set) {
    std::array<FeatureCode, kSetCount> masks{};
    for (int s = 0; s < kSetCount; ++s)
        if (set == "all" || set == kSetNames[s]) masks[s] = full_mask(static_cast<FeatureSet>(s));
    if (set != "all") set_named(set);
    return masks;
}

// frames x features, 0 or 1 each.
template <typename Bit>
py::array_t<std::uint8_t> bit_matrix(std::size_t frames, std::size_t features, Bit bit) {
    py::array_t<std::uint8_t> out({frames, features});
    auto m = out.mutable_unchecked<2>();
    for (std::size_t f = 0; f < frames; ++f)
        for (std::size_t k = 0; k < features; ++k) m(f, k) = bit(f, k) ? 1 : 0;
    return out;
}

py::array_t<float> positions_of(const Poses& poses) {
    py::array_t<float> out({static_cast<std::size_t>(poses.frames), kJointCount, std::size_t{3}});
    auto m = out.mutable_unchecked<3>();
    for (int f = 0; f < poses.frames; ++f)
        for (std::size_t j = 0; j < kJointCount; ++j) {
            const Vec3& p = poses.frame(f)[j];
            m(f, j, 0) = p.x;
            m(f, j, 1) = p.y;
            m(f, j, 2) = p.z;
        }
    return out;
}

py::dict hit_dict(const IndexedMotion& m, std::int32_t start, std::int32_t end, std::int32_t fire, double score,
                  const std::string& pattern) {
    py::dict d;
    d["file"] = m.path;
    d["start"] = start;
    d["end"] = end;
    d["fire"] = fire;
    d["start_s"] = start / m.fps;
    d["end_s"] = end / m.fps;
    d["score"] = score;
    d["pattern"] = pattern;
    return d;
}

// Calls the Python callback for each trigger, on the pipeline's sink thread (the caller's
// thread, which holds the GIL only for the call).
struct CallbackSink final : stream::Sink {
    py::function callback;
    double fps = 0;
    void trigger(const stream::Trigger& t, const Pattern& p, double latency_us) override {
        py::gil_scoped_acquire gil;
        callback(p.name, t.frame, static_cast<double>(t.frame) / fps, latency_us);
    }
};

py::dict summary_dict(const stream::Summary& s) {
    py::dict d;
    d["frames"] = s.frames;
    d["triggers"] = s.triggers;
    d["dropped"] = s.dropped;
    d["segments"] = s.segments;
    d["frames_per_s"] = s.frames_per_s;
    d["latency_p99_us"] = s.latency_p99_us;
    return d;
}

}  // namespace

PYBIND11_MODULE(kinedex, m) {
    m.doc() = "kinedex: content-based retrieval and live recognition of motion-capture data";
    m.attr("__version__") = KINEDEX_VERSION;
    py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

    std::vector<std::string> features, templates, joints;
    for (int s = 0; s < kSetCount; ++s)
        for (int b = 0; b < kSetSize[s]; ++b) features.emplace_back(feature_name(static_cast<FeatureSet>(s), b));
    for (auto n : kTemplateFeatureNames) templates.emplace_back(n);
    for (auto n : kJointNames) joints.emplace_back(n);
    m.attr("feature_names") = features;
    m.attr("template_feature_names") = templates;
    std::vector<std::string> directions;
    for (auto n : kDirectionFeatureNames) directions.emplace_back(n);
    m.attr("direction_feature_names") = directions;
    m.attr("joint_names") = joints;

    py::class_<PyMotion>(m, "Motion", "A motion file read with its rig mapped, poses and features computed.")
        .def_property_readonly("path", [](const PyMotion& p) { return p.loaded.motion.path; })
        .def_property_readonly("fps", [](const PyMotion& p) { return p.loaded.poses.fps; })
        .def_property_readonly("frames", [](const PyMotion& p) { return p.loaded.poses.frames; })
        .def_property_readonly(
            "positions", [](const PyMotion& p) { return positions_of(p.loaded.poses); },
            "Joint positions, frames x len(joint_names) x 3, in the file's units, y up.")
        .def_property_readonly(
            "features",
            [](const PyMotion& p) {
                constexpr std::size_t kFeatures = kSetSize[0] + kSetSize[1] + kSetSize[2];
                return bit_matrix(p.codes.size(), kFeatures, [&](std::size_t f, std::size_t k) {
                    std::size_t first = 0;
                    int s = 0;
                    while (k >= first + kSetSize[s]) first += kSetSize[s++];
                    return (p.codes[f][s] >> (k - first)) & 1;
                });
            },
            "The 31 relational features, frames x 31 (0/1), in feature_names' order.")
        .def_property_readonly(
            "template_features",
            [](const PyMotion& p) {
                const auto codes = compute_template_features(p.loaded.poses, p.loaded.units);
                return bit_matrix(codes.size(), kTemplateFeatureCount,
                                  [&](std::size_t f, std::size_t k) { return (codes[f] >> k) & 1; });
            },
            "The 39 features of motion templates, frames x 39 (0/1), in template_feature_names' order.")
        .def_property_readonly(
            "direction_features",
            [](const PyMotion& p) {
                const auto codes = compute_direction_features(p.loaded.poses, p.loaded.units);
                return bit_matrix(codes.size(), kDirectionFeatureCount,
                                  [&](std::size_t f, std::size_t k) { return (codes[f] >> k) & 1; });
            },
            "The twelve direction features (the directional51 set's beyond the 39), frames x 12 (0/1), in "
            "direction_feature_names' order.")
        .def(
            "segments",
            [](const PyMotion& p, const std::string& set) {
                py::list out;
                for (const Segment& s : segment(p.codes, set_named(set)))
                    out.append(py::make_tuple(s.start, s.start + s.length, s.code));
                return out;
            },
            py::arg("set"), "The F-segments of one set (lower, upper, mixed): (start, end, code), end exclusive.");

    m.def(
        "read",
        [](const std::string& path, const std::string& asf) {
            LoadOptions options;
            options.asf = asf;
            PyMotion p{load_motion(path, options), {}};
            p.codes = compute_features(p.loaded.poses, p.loaded.units);
            return p;
        },
        py::arg("path"), py::arg("asf") = "",
        "Reads a BVH or AMC file (AMC: with the given ASF, or the one beside it).");

    py::class_<Pattern>(m, "Pattern", "A motion template or a segment pattern, as in pattern files.")
        .def_readonly("name", &Pattern::name)
        .def_property_readonly("kind", [](const Pattern& p) { return p.motion_template() ? "template" : "segments"; })
        .def("save", [](const Pattern& p, const std::string& path) { write_file_atomic(path, pattern_to_json(p)); })
        .def("__repr__", [](const Pattern& p) {
            return "<kinedex.Pattern '" + p.name + "' (" + (p.motion_template() ? "template" : "segments") + ")>";
        });
    m.def(
        "load_pattern", [](const std::string& path) { return pattern_from_json(path, read_file(path)); },
        py::arg("path"));
    m.def(
        "learn",
        [](const std::string& name, const std::vector<std::string>& examples, const std::vector<std::string>& negatives,
           const std::string& kind, const std::string& features, const std::string& set,
           const std::vector<std::string>& performers, const std::vector<std::string>& negative_performers) {
            if (examples.empty()) throw py::value_error("learn needs at least one example clip");
            if (!performers.empty() && performers.size() != examples.size())
                throw py::value_error("performers: one per example clip");
            if (!negative_performers.empty() && negative_performers.size() != negatives.size())
                throw py::value_error("negative_performers: one per negative clip");
            std::vector<ClipFeatures> ex, neg;
            for (const auto& c : examples) ex.push_back(clip_features(c, {}));
            for (const auto& c : negatives) neg.push_back(clip_features(c, {}));
            Pattern p;
            if (kind == "template") {
                // As kinedex learn: every candidate set's columns, the choice core's.
                const std::optional<PatternFeatures> named =
                    features == "auto" ? std::nullopt : parse_pattern_features(features);
                if (features != "auto" && !named)
                    throw py::value_error("no pattern features '" + features + "' (auto, relational31, templates39 or directional51)");
                const std::vector<PatternFeatures> sets = learning_sets(named);
                std::vector<ClipColumns> ec, nc;
                for (const auto& c : ex) ec.push_back(clip_columns(c, sets));
                for (const auto& c : neg) nc.push_back(clip_columns(c, sets));
                std::vector<LearnClip> e, n;
                for (std::size_t i = 0; i < ec.size(); ++i)
                    e.push_back({&ec[i], performers.empty() ? "" : performers[i]});
                for (std::size_t i = 0; i < nc.size(); ++i)
                    n.push_back({&nc[i], negative_performers.empty() ? "" : negative_performers[i]});
                LearnTemplateJob job;
                job.name = name;
                job.examples = e;
                job.negatives = n;
                job.options.features = named;
                job.options.choose_region = set == "auto";
                if (set != "auto" && set != "all") job.options.region = set_named(set);
                job.pattern = &p;
                job.Run();
            } else if (kind == "segments") {
                const FeatureSet s = set_named(set == "all" || set == "auto" ? "lower" : set);
                std::vector<std::vector<FrameCodes>> e, n;
                for (const auto& c : ex) e.emplace_back(c.codes().begin(), c.codes().end());
                for (const auto& c : neg) n.emplace_back(c.codes().begin(), c.codes().end());
                SegmentLearning learning;
                p = Pattern{name,
                            learn_segment_pattern(e, n, ex[0].motion.poses.fps, s, full_mask(s), QueryMode::adaptive,
                                                  2.0, learning),
                            {},
                            false};
            } else {
                throw py::value_error("no pattern kind '" + kind + "' (template or segments)");
            }
            p.examples = examples;
            return p;
        },
        py::arg("name"), py::arg("examples"), py::arg("negatives") = std::vector<std::string>{},
        py::arg("kind") = "template", py::arg("features") = "auto", py::arg("set") = "auto",
        py::arg("performers") = std::vector<std::string>{}, py::arg("negative_performers") = std::vector<std::string>{},
        "Learns a pattern from example clips (FILE or FILE@START:END), with negatives for its threshold, as kinedex "
        "learn does: with performers (one per example) the set, region and threshold are chosen leaving each "
        "performer out in turn (docs/patterns.md).");

    py::class_<Index>(m, "Index", "The inverted-file index of a motion library.")
        .def_static(
            "build",
            [](const std::vector<std::string>& paths) {
                std::vector<MotionFeatures> motions;
                MotionLoader loader;
                for (const auto& path : expand_motion_paths(paths)) {
                    const LoadedMotion lm = loader.load(path);
                    motions.push_back(index_entry(path, lm, compute_features(lm.poses, lm.units)));
                }
                return build_index(motions);
            },
            py::arg("paths"), "Indexes motion files (folders: every motion file below them).")
        .def_static("open", &read_index, py::arg("path"))
        .def("save", [](const Index& i, const std::string& path) { write_index(path, i); })
        .def_property_readonly("motions",
                               [](const Index& i) {
                                   py::list out;
                                   for (const auto& m : i.motions) out.append(py::make_tuple(m.path, m.frames, m.fps));
                                   return out;
                               })
        .def(
            "query",
            [](const Index& index, const std::string& example, const std::string& set, const std::string& mode) {
                const ClipFeatures clip = clip_features(example, {});
                py::list out;
                for (const Hit& h : query_by_example(index, clip.codes(), masks_of(set), mode_named(mode)))
                    out.append(hit_dict(index.motions[h.motion], h.start, h.end, h.fire, h.score, "example"));
                return out;
            },
            py::arg("example"), py::arg("set") = "all", py::arg("mode") = "adaptive",
            "Hits of an example clip, best first (as `kinedex query`).")
        .def(
            "search",
            [](const Index& index, const std::vector<Pattern>& patterns) {
                py::list out;
                for (const LibraryHit& h : search_library(index, patterns))
                    out.append(
                        hit_dict(index.motions[h.motion], h.start, h.end, h.fire, h.score, patterns[h.pattern].name));
                return out;
            },
            py::arg("patterns"), "Hits of the patterns, best first (as `kinedex search`).");

    m.def(
        "replay",
        [](const std::string& path, std::vector<Pattern> patterns, py::function callback, double speed) {
            CallbackSink sink;
            sink.callback = std::move(callback);
            Motion motion = read_motion(path);
            sink.fps = motion.fps;
            drivers::FileReplaySource source(std::move(motion), speed);
            stream::Pipeline pipeline(std::move(patterns), {&sink});
            stream::Summary summary;
            {
                py::gil_scoped_release nogil;  // the callback takes it back for each trigger
                summary = pipeline.run(source);
            }
            return summary_dict(summary);
        },
        py::arg("path"), py::arg("patterns"), py::arg("callback"), py::arg("speed") = 0.0,
        "Plays a motion file through the live pipeline, calling callback(name, frame, t, latency_us) per trigger; "
        "speed 0 is as fast as it goes, 1 real time.");
}
