#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "kinedex/core/offline/clip_features.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/segmentation.hpp"
#include "kinedex/core/runtime/template_features.hpp"
#include "motion.hpp"

namespace py = pybind11;

namespace kinedex::python {

namespace {

// Rows [start, end) of a per-frame code list as a bit matrix.
template <typename Code>
py::array_t<std::uint8_t> code_rows(const std::vector<Code>& codes, const PyMotion& p, std::size_t features) {
    return bit_matrix(static_cast<std::size_t>(p.frames()), features, [&](std::size_t f, std::size_t k) {
        return (codes[static_cast<std::size_t>(p.start) + f] >> k) & 1;
    });
}

PyMotion read_clip(const std::string& clip, const std::string& asf, const std::string& units) {
    LoadOptions options;
    options.asf = asf;
    ClipFeatures c = clip_features(clip, options);
    PyMotion p{std::move(c.motion), std::move(c.all), c.start, c.end, {}};
    if (units == "auto") {
        p.unit = length_unit(p.loaded);
    } else if (const auto u = parse_length_unit(units)) {
        p.unit = *u;
    } else {
        throw py::value_error("units must be auto, m, cm, in, mm or cmu, got '" + units + "'");
    }
    return p;
}

}  // namespace

void bind_motion(py::module_& m) {
    py::class_<PyMotion>(m, "Motion",
                         "A motion file (or a clip of one) read with its rig mapped, poses and features computed. "
                         "Features are computed over the whole file and cut to the clip, as in `kinedex features`.")
        .def_property_readonly(
            "path", [](const PyMotion& p) { return p.loaded.motion.path; }, "The file read.")
        .def_property_readonly(
            "fps", [](const PyMotion& p) { return p.loaded.poses.fps; }, "Frames per second.")
        .def_property_readonly("frames", &PyMotion::frames, "Frames of the clip.")
        .def_property_readonly(
            "start", [](const PyMotion& p) { return p.start; }, "The clip's first frame in the file.")
        .def_property_readonly(
            "length_unit", [](const PyMotion& p) { return p.unit.name; },
            "The unit of the file's lengths (m, cm, in, mm, or cmu: CMU's BVH conversions, 1/0.45 inch): metres for "
            "ASF/AMC; for BVH the one named to read(), "
            "or guessed from the body's length (length_unit_guessed).")
        .def_property_readonly(
            "length_unit_guessed", [](const PyMotion& p) { return p.unit.guessed; },
            "Whether length_unit was guessed (a BVH file names none) rather than known or named.")
        .def_property_readonly(
            "positions",
            [](const PyMotion& p) {
                Poses clip{p.loaded.poses.fps,
                           p.frames(),
                           {p.loaded.poses.joints.begin() + static_cast<std::ptrdiff_t>(p.start) * kJointCount,
                            p.loaded.poses.joints.begin() + static_cast<std::ptrdiff_t>(p.end) * kJointCount}};
                return positions_of(clip, p.unit.metres);
            },
            "Joint positions in metres, frames x len(joint_names) x 3, y up (right-handed).")
        .def_property_readonly(
            "features",
            [](const PyMotion& p) {
                constexpr std::size_t kFeatures = kSetSize[0] + kSetSize[1] + kSetSize[2];
                return bit_matrix(static_cast<std::size_t>(p.frames()), kFeatures, [&](std::size_t f, std::size_t k) {
                    std::size_t first = 0;  // the feature's set, and its bit in that set's code
                    int s = 0;
                    while (k >= first + kSetSize[s]) first += kSetSize[s++];
                    return (p.codes[static_cast<std::size_t>(p.start) + f][s] >> (k - first)) & 1;
                });
            },
            "The 31 relational features, frames x 31 (0/1), in feature_names' order.")
        .def_property_readonly(
            "template_features",
            [](const PyMotion& p) {
                return code_rows(compute_template_features(p.loaded.poses, p.loaded.units), p, kTemplateFeatureCount);
            },
            "The 39 features of motion templates, frames x 39 (0/1), in template_feature_names' order.")
        .def_property_readonly(
            "direction_features",
            [](const PyMotion& p) {
                return code_rows(compute_direction_features(p.loaded.poses, p.loaded.units), p, kTrackerFeatureCount);
            },
            "The direction tracker's features (the first twelve are the directional51 set's beyond the 39; "
            "the first twenty the gestures20 set; then gait11's three gait features, gait12's quick steps and "
            "gestures22's forearm swings), "
            "frames x 26 (0/1), in "
            "direction_feature_names' order.")
        .def(
            "segments",
            [](const PyMotion& p, const std::string& set) {
                const std::span<const FrameCodes> clip(p.codes.data() + p.start, static_cast<std::size_t>(p.frames()));
                py::list out;
                for (const Segment& s : segment(clip, set_named(set)))
                    out.append(py::make_tuple(s.start, s.start + s.length, s.code));
                return out;
            },
            py::arg("set"),
            "The F-segments of one set (lower, upper, mixed) in the clip: (start, end, code), frames of the clip, "
            "end exclusive.")
        .def("__repr__", [](const PyMotion& p) {
            return "<kinedex.Motion '" + p.loaded.motion.path + "' frames " + std::to_string(p.start) + "-" +
                   std::to_string(p.end) + " at " + std::to_string(p.loaded.poses.fps) + " fps>";
        });

    m.def(
        "read", &read_clip, py::arg("path"), py::arg("asf") = "", py::arg("units") = "auto",
        "Reads a BVH or AMC file, or a clip of one (FILE@START:END, frames, end exclusive, as the command line "
        "takes). AMC: with the given ASF, or the one beside it. units: the file's length unit (m, cm, in, mm, cmu), or "
        "auto (AMC: metres; BVH: guessed from the body's length).");
}

}  // namespace kinedex::python
