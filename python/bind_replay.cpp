#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>

#include "bindings.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/drivers/file_replay.hpp"
#include "kinedex/stream/pipeline.hpp"
#include "kinedex/stream/summary_figures.hpp"

namespace py = pybind11;

namespace kinedex::python {

namespace {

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
    auto put = [&](const std::string& name, auto value) { d[py::str(name)] = value; };
    stream::each_flat_summary_figure(s, put, put);
    py::dict source;  // the source's own counters, as the JSON sink's summary has them
    for (const auto& [k, v] : s.source_counters) source[py::str(k)] = v;
    d["source"] = source;
    return d;
}

py::dict replay(const std::string& path, std::vector<Pattern> patterns, py::function callback, double speed) {
    // 0 (as fast as it goes), or a factor of real time as `kinedex replay --speed` takes it.
    if (!std::isfinite(speed) || (speed != 0 && !(speed >= 0.001 && speed <= 1000)))
        throw py::value_error("speed must be 0 (as fast as it goes) or a factor from 0.001 to 1000, got " +
                              std::to_string(speed));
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
}

}  // namespace

void bind_replay(py::module_& m) {
    m.def("replay", &replay, py::arg("path"), py::arg("patterns"), py::arg("callback"), py::arg("speed") = 0.0,
          "Plays a motion file through the live pipeline, calling callback(name, frame, t, latency_us) per "
          "trigger; speed 0 is as fast as it goes, 1 real time (0.001 to 1000). Returns the run's summary.");
}

}  // namespace kinedex::python
