#include "cli/serve_live.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "cli/http_guard.hpp"
#include "cli/pose_json.hpp"
#include "cli/sources.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/pattern_choice.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/pattern_sensitivity.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/core/offline/wire_name.hpp"
#include "kinedex/core/runtime/mt_matcher.hpp"
#include "kinedex/drivers/file_replay.hpp"
#include "kinedex/stream/clock.hpp"
#include "kinedex/stream/summary_figures.hpp"

namespace kinedex::cli {

namespace {

using namespace std::chrono_literals;

// Wall-clock milliseconds (what a page's Date.now() reads) of a steady-clock instant.
double wall_ms_of(std::int64_t steady_ns) {
    const double wall_now =
        std::chrono::duration<double, std::milli>(std::chrono::system_clock::now().time_since_epoch()).count();
    return wall_now - static_cast<double>(stream::now_ns() - steady_ns) / 1e6;
}

nlohmann::json pattern_names(std::span<const Pattern> patterns) {
    nlohmann::json names = nlohmann::json::array();
    for (const Pattern& p : patterns)
        names.push_back({{"name", p.name}, {"kind", p.segment_pattern() ? "segments" : "template"}});
    return names;
}

nlohmann::json summary_json(const stream::Summary& s, double fps) {
    nlohmann::json j = nlohmann::json::object();
    auto put = [&](const std::string& name, auto value) { j[name] = value; };
    stream::each_flat_summary_figure(s, put, put);
    // The source's own counters (lost, kernel_dropped, ...), as the JSON sink's summary has them.
    j["source"] = nlohmann::json::object();
    for (const auto& [k, v] : s.source_counters) j["source"][k] = v;
    j["fps"] = fps;
    return j;
}

// The pipeline's sink for the pages: triggers, progress and the summary, as events; one
// for all the passes of a loop. Triggers go out at once, except in a burst (a replay far
// faster than real time fires them faster than a page can show): within `batch` of the
// last message they wait for the next trigger, tick, pass or the end, and go out
// together, one message, so that the page (and the browser's processes, on the same cores
// as the pipeline) wake once for them. A paced stream's batch is kBatch; a replay as fast
// as it goes, which fires all the time, sends its triggers every kEvery. A message lists
// at most kListed of them, the newest, and counts the others ("unlisted"): a page shows
// the last hundred. A looping replay starts and ends a stream on every pass, many times a
// second at full speed: its `stream` and `summary` events go out at most every kEvery (a
// different stream at once), the last summary always.
class PageSink final : public stream::Sink {
public:
    static constexpr auto kBatch = std::chrono::milliseconds(20);
    static constexpr auto kEvery = std::chrono::milliseconds(250);
    static constexpr std::size_t kListed = 20;
    PageSink(EventHub& hub, std::chrono::milliseconds batch) : hub_(hub), batch_(batch) {
        pending_ = nlohmann::json::array();
    }

    // A pass begins: its stream, at `fps`.
    void begin(const nlohmann::json& stream_event, double fps) {
        fps_ = fps;
        const auto now = std::chrono::steady_clock::now();
        if (stream_event == last_stream_ && now - stream_sent_ < kEvery) return;
        hub_.publish("stream", stream_event);
        last_stream_ = stream_event, stream_sent_ = now;
    }
    // The last pass has ended: what waits goes out.
    void end() {
        flush();
        if (!held_summary_.is_null()) hub_.publish("summary", held_summary_);
        held_summary_ = nullptr;
    }

    void trigger(const stream::Trigger& t, const Pattern& p, double latency_us) override {
        if (pending_.size() == kListed) pending_.erase(pending_.begin()), ++unlisted_;
        nlohmann::json fired = {{"pattern", p.name}, {"frame", t.frame},         {"t", t.t},
                                {"score", t.score},  {"latency_us", latency_us}, {"wall_ms", wall_ms_of(t.arrival_ns)}};
        if (!t.performer.empty()) {  // several performers: whose, and its number in the stream
            fired["performer"] = t.performer;
            fired["performer_index"] = t.performer_index;
        }
        pending_.push_back(std::move(fired));
        flush_if_due();
    }
    void continuous(const stream::Continuous& c, std::span<const Pattern> patterns) override {
        flush();
        nlohmann::json values = nlohmann::json::array();
        for (std::size_t i = 0; i < patterns.size(); ++i)
            values.push_back({{"name", patterns[i].name},
                              {"progress", c.patterns[i].progress},
                              {"distance", c.patterns[i].distance},
                              {"on", c.patterns[i].on}});
        nlohmann::json tick = {{"frame", c.frame}, {"t", c.t}, {"patterns", values}};
        if (!c.performer.empty()) {
            tick["performer"] = c.performer;
            tick["performer_index"] = c.performer_index;
        }
        hub_.publish("progress", tick);
    }
    void patterns_changed(std::span<const Pattern> patterns) override {
        flush();
        hub_.publish("patterns", {{"patterns", pattern_names(patterns)}});
    }
    void finish(const stream::Summary& s) override {
        flush_if_due();
        const auto now = std::chrono::steady_clock::now();
        if (now - summary_sent_ < kEvery) return void(held_summary_ = summary_json(s, fps_));
        hub_.publish("summary", summary_json(s, fps_));
        summary_sent_ = now, held_summary_ = nullptr;
    }

private:
    void flush_if_due() {
        if (std::chrono::steady_clock::now() - sent_ >= batch_) flush();
    }
    void flush() {
        if (pending_.empty()) return;
        hub_.publish("triggers", {{"triggers", pending_}, {"unlisted", unlisted_}});
        pending_ = nlohmann::json::array();
        unlisted_ = 0;
        sent_ = std::chrono::steady_clock::now();
    }
    EventHub& hub_;
    std::chrono::milliseconds batch_;
    double fps_ = 0;
    nlohmann::json pending_;
    std::size_t unlisted_ = 0;
    std::chrono::steady_clock::time_point sent_{}, stream_sent_{}, summary_sent_{};
    nlohmann::json last_stream_, held_summary_;  // held: the newest summary, not yet sent
};

}  // namespace

LiveSession::LiveSession(LiveConfig config, EventHub& hub) : config_(std::move(config)), hub_(hub) {
    for (const auto& path : config_.pattern_files) {
        PatternFile file = read_pattern_file(path);
        std::string& name = file.pattern.name;
        if (!is_wire_safe_name(name)) {
            const std::string mapped = wire_safe_name(name);
            std::fprintf(stderr,
                         "kinedex: %s: the pattern's name '%s' holds characters OSC forbids in an address: it is '%s' "
                         "here (docs/osc.md, \"Names on the wire\")\n",
                         path.c_str(), name.c_str(), mapped.c_str());
            name = mapped;
        }
        if (file.osc) file_routes_[name] = *file.osc;
        if (file.midi) file_midi_[name] = *file.midi;
        std::erase_if(patterns_, [&](const Pattern& q) { return q.name == name; });
        patterns_.push_back(std::move(file.pattern));
    }
    if (!config_.show) return;
    for (const TakeInfo& t : config_.show->takes()) {
        try {
            LoadedMotion m = load_motion(config_.show->take_file(t.id));
            examples_.push_back({t.id, t.label, std::make_shared<const Poses>(std::move(m.poses))});
        } catch (const InputError& e) {
            std::fprintf(stderr, "kinedex: warning: take %s left out (its file is kept): %s\n", t.id.c_str(), e.what());
        }
    }
}

std::vector<Pattern> LiveSession::live_patterns() const {
    std::vector<Pattern> out;
    for (const Pattern& p : patterns_) {
        const auto it = sensitivity_.find(p.name);
        out.push_back(it == sensitivity_.end() ? p : at_sensitivity(p, it->second));
    }
    return out;
}

bool LiveSession::swap_in() {
    // The pipeline takes it at its next frame; a run just starting (or just ending) refuses
    // it for a moment: the next run starts with live_patterns() anyway.
    for (int tries = 0; tries < 200; ++tries) {
        {
            const std::lock_guard lock(mutex_);
            if (!pipeline_) return false;
            if (pipeline_->swap_patterns(live_patterns())) return true;
        }
        std::this_thread::sleep_for(5ms);
    }
    return false;
}

void LiveSession::publish_recording() {
    hub_.publish("recording", {{"recording", recording_},
                               {"recording_s", setup_.fps > 0 ? recording_poses_.frames / setup_.fps : 0.0}});
}

LiveSession::~LiveSession() {
    // The stream's thread stops the viewer's when it ends: it goes first.
    stream_thread_.request_stop();
    if (stream_thread_.joinable()) stream_thread_.join();
    view_thread_.request_stop();
}

void LiveSession::start(std::stop_token stop) {
    // The viewer first: the stream's thread stops it when the stream ends.
    view_thread_ = std::jthread([this](std::stop_token own) {
        try {  // the viewer allocates (recordings, events): out of memory ends the view, not serve
            view(own);
        } catch (const std::exception& e) {
            hub_.publish("error", {{"detail", std::string("the viewer stopped: ") + e.what()}});
        }
    });
    stream_thread_ = std::jthread([this, stop](std::stop_token own) {
        std::stop_source both;
        const auto forward = [&] { both.request_stop(); };
        std::stop_callback from_caller(stop, forward), from_owner(own, forward);
        try {
            run_stream(both.get_token());
        } catch (const std::exception& e) {
            hub_.publish("error", {{"detail", e.what()}});
        }
        view_thread_.request_stop();
    });
}

void LiveSession::run_stream(std::stop_token stop) {
    // A replayed file is read once; a loop replays it from memory.
    std::optional<Motion> replayed;
    if (!config_.replay.empty()) replayed = read_motion(config_.replay, config_.motion.load());
    PageSink sink(hub_, config_.unpaced() ? PageSink::kEvery : PageSink::kBatch);
    do {
        const std::unique_ptr<stream::Source> source =
            !replayed ? open_device(config_.device, config_.motion, stop)
                      : std::make_unique<drivers::FileReplaySource>(*replayed, config_.speed, config_.motion.load().up);
        const std::string name = source->setup().name;
        // Several performers: each one's name, for its skeleton and triggers on the page.
        std::vector<std::string> performers;
        if (source->performers() > 1)
            for (int k = 0; k < source->performers(); ++k) performers.push_back(source->performer_name(k));
        source->on_event([this, name](const stream::SourceEvent& e) {
            hub_.publish("source", {{"event", e.kind}, {"t", e.t}, {"source", name}, {"detail", e.detail}});
        });
        const stream::StreamSetup setup = source->setup();
        stream::PipelineOptions options;
        options.swap_history_s = 8;
        // What the page learns is in the 31 features (learn()): the 39 only if a file needs them.
        options.swap_templates39 = false;
        options.pose_tap = &tap_;
        // Bars at thousands of times real time would show nothing: an unpaced replay has none.
        // Its threads sleep rather than poll (unlike `kinedex replay --speed max`): beside the
        // server's and the browser's threads, a polling thread only takes a core from the
        // one it waits for (docs/design.md).
        options.continuous_hz = config_.unpaced() ? 0 : config_.continuous_hz;
        std::optional<stream::Pipeline> pipeline;
        {
            const std::lock_guard lock(mutex_);
            setup_ = setup;
            performers_ = performers;
            have_setup_ = true;
            // A show's outputs first: a cue never waits for the page's JSON.
            std::vector<stream::Sink*> sinks = config_.sinks;
            sinks.push_back(&sink);
            pipeline.emplace(live_patterns(), std::move(sinks), options);
            pipeline_ = &*pipeline;
            source_ = source.get();
            sink.begin({{"source", name},
                        {"fps", setup.fps},
                        {"unpaced", config_.unpaced()},
                        {"display_hz", config_.pose_hz()},
                        {"performers", performers},
                        {"patterns", pattern_names(patterns_)}},
                       setup.fps);
        }
        const stream::Summary summary = pipeline->run(*source, stop);
        const std::lock_guard lock(mutex_);
        pipeline_ = nullptr;
        source_ = nullptr;
        summary_ = summary_json(summary, setup.fps);
        ++runs_;
    } while (config_.loop && !stop.stop_requested());
    sink.end();
    hub_.publish("end", nlohmann::json::object());
}

// Poses from the tap: all kept while recording, the latest sent at the display rate.
void LiveSession::view(std::stop_token stop) {
    std::vector<stream::PoseSample> taken(4096);
    auto last_sent = std::chrono::steady_clock::now() - 1s;
    const auto every = std::chrono::duration<double>(1.0 / config_.pose_hz());
    while (!stop.stop_requested()) {
        bool recording = false;
        {
            const std::lock_guard lock(mutex_);
            recording = recording_;
        }
        // Recording takes every frame, often enough that the ring never fills; the display
        // needs a pose a tick (a full ring costs the per-frame thread a failed push).
        if (!recording) std::this_thread::sleep_for(every);
        const std::size_t n = tap_.take(taken);
        if (n == 0) {
            std::this_thread::sleep_for(5ms);
            continue;
        }
        double fps = 0;
        std::vector<std::string> names;
        {
            const std::lock_guard lock(mutex_);
            fps = setup_.fps;
            // A body first heard once running (Source::performer_slots): named from its first
            // pose on, and the first performer with it.
            for (std::size_t i = 0; i < n && source_; ++i)
                if (const auto k = static_cast<std::size_t>(taken[i].performer); k > 0 && k >= performers_.size()) {
                    for (std::size_t j = performers_.size(); j <= k; ++j)
                        performers_.push_back(source_->performer_name(static_cast<int>(j)));
                }
            names = performers_;
            if (recording_)
                for (std::size_t i = 0; i < n; ++i)
                    if (taken[i].performer == 0) record(taken[i]);  // the first performer's examples
        }
        const auto now = std::chrono::steady_clock::now();
        if (now - last_sent >= every) {
            last_sent = now;
            // Each performer's latest pose, one event each (named when there are several).
            std::array<const stream::PoseSample*, stream::kMaxPerformers> latest{};
            for (std::size_t i = 0; i < n; ++i) latest[static_cast<std::size_t>(taken[i].performer)] = &taken[i];
            for (std::size_t k = 0; k < latest.size(); ++k) {
                const stream::PoseSample* s = latest[k];
                if (!s) continue;
                nlohmann::json pose = {{"frame", s->frame},
                                       {"t", fps > 0 ? static_cast<double>(s->frame) / fps : 0.0},
                                       {"joints", joints_json(s->joints.data())},
                                       {"features", feature_bits(s->codes)},
                                       {"tap_dropped", tap_.dropped()}};
                if (k < names.size()) {
                    pose["performer"] = names[k];
                    pose["performer_index"] = k;
                }
                hub_.publish("pose", pose);
            }
        }
        if (recording && n < taken.size()) std::this_thread::sleep_for(5ms);
    }
}

void LiveSession::record(const stream::PoseSample& s) {
    std::vector<Vec3>& joints = recording_poses_.joints;
    const auto limit = static_cast<int>(std::llround(config_.record_limit_s * std::max(setup_.fps, 1.0)));
    if (recording_poses_.frames >= limit) return void(recording_full_ = true);
    // A pose the tap dropped repeats the one before (up to a second), so the example keeps
    // the stream's time.
    const std::int64_t missing =
        recording_next_ < 0 ? 0 : std::min<std::int64_t>(s.frame - recording_next_, std::llround(setup_.fps));
    if (missing > 0 && recording_poses_.frames > 0) {
        std::array<Vec3, kJointCount> last;  // a copy: inserting a vector's own elements is not allowed
        std::copy(joints.end() - kJointCount, joints.end(), last.begin());
        for (std::int64_t m = 0; m < missing && recording_poses_.frames < limit; ++m, ++recording_poses_.frames)
            joints.insert(joints.end(), last.begin(), last.end());
    }
    if (recording_poses_.frames >= limit) return void(recording_full_ = true);
    joints.insert(joints.end(), s.joints.begin(), s.joints.end());
    ++recording_poses_.frames;
    recording_next_ = s.frame + 1;
}

nlohmann::json LiveSession::state() const {
    const std::lock_guard lock(mutex_);
    nlohmann::json labels = nlohmann::json::object();
    for (const Example& e : examples_)
        if (!e.label.empty()) labels[e.label] = labels.value(e.label, 0) + 1;
    return {{"device", stream_name()},
            {"summary", summary_},
            {"runs", runs_},
            {"running", pipeline_ != nullptr},
            {"fps", have_setup_ ? setup_.fps : 0.0},
            {"performers", performers_},
            {"patterns", pattern_names(patterns_)},
            {"recording", recording_},
            {"recording_s", setup_.fps > 0 ? recording_poses_.frames / setup_.fps : 0.0},
            {"recording_full", recording_full_},
            {"record_limit_s", config_.record_limit_s},
            {"examples", labels}};
}

void LiveSession::record_start() {
    const std::lock_guard lock(mutex_);
    if (!have_setup_) throw InputError("no stream to record from yet");
    if (recording_)
        throw InputError(fmt::format("a recording is under way already ({:.1f} s): stop it first",
                                     setup_.fps > 0 ? recording_poses_.frames / setup_.fps : 0.0));
    if (examples_.size() >= kMaxExamples)
        throw InputError(fmt::format("{} examples are kept already, the most a session keeps: {}", kMaxExamples,
                                     config_.show ? "delete takes" : "learn, or restart serve"));
    recording_ = true;
    recording_full_ = false;
    recording_poses_ = Poses{setup_.fps, 0, {}};
    recording_next_ = -1;
    tap_.every_frame(true);
    publish_recording();
}

nlohmann::json LiveSession::record_stop(const std::string& label) {
    Poses poses;
    bool full = false;
    {
        const std::lock_guard lock(mutex_);
        if (!recording_) throw InputError("no recording under way");
        // A label refused leaves the recording under way: Stop again with another.
        const bool unlabelled_kept = config_.show && label.empty();
        if (!unlabelled_kept && !is_valid_name(label))
            throw InputError(std::string("a label is a name: ") + kNameRule + " (the recording goes on)");
        recording_ = false;
        tap_.every_frame(false);
        publish_recording();
        // An example a template can be learned from: a few of its columns at least.
        const int shortest = static_cast<int>(std::ceil(setup_.fps / 4));
        if (recording_poses_.frames < shortest)
            throw InputError(fmt::format("the recording has {} frames, an example needs {} (a quarter of a second)",
                                         recording_poses_.frames, shortest));
        poses = std::move(recording_poses_);
        recording_poses_ = Poses{setup_.fps, 0, {}};
        full = recording_full_;
    }
    // The take's files are written outside the lock: the viewer and the pages go on.
    const std::string id = config_.show ? config_.show->save_take(poses, label).id : "";
    const int frames = poses.frames;
    int of_label = 0;
    {
        const std::lock_guard lock(mutex_);
        examples_.push_back({id, label, std::make_shared<const Poses>(std::move(poses))});
        for (const Example& e : examples_) of_label += !label.empty() && e.label == label;
    }
    nlohmann::json out = {{"label", label}, {"frames", frames}, {"examples_of_label", of_label}};
    if (!id.empty()) out["take"] = id;
    if (full)
        out["warning"] = fmt::format("the recording reached its limit of {:g} s: the example is its first {:g} s",
                                     config_.record_limit_s, config_.record_limit_s);
    hub_.publish("takes", {{"takes", takes()}});
    return out;
}

nlohmann::json LiveSession::takes() const {
    const std::lock_guard lock(mutex_);
    nlohmann::json out = nlohmann::json::array();
    for (const Example& e : examples_)
        if (!e.id.empty())
            out.push_back({{"id", e.id},
                           {"label", e.label},
                           {"frames", e.poses->frames},
                           {"seconds", e.poses->fps > 0 ? e.poses->frames / e.poses->fps : 0.0}});
    return out;
}

void LiveSession::label_take(const std::string& id, const std::string& label) {
    if (!config_.show) throw InputError("takes are kept by kinedex show only");
    if (!label.empty() && !is_valid_name(label)) throw InputError(std::string("a label is a name: ") + kNameRule);
    {
        const std::lock_guard lock(mutex_);
        const auto it = std::find_if(examples_.begin(), examples_.end(), [&](const Example& e) { return e.id == id; });
        if (it == examples_.end()) throw InputError("no take '" + id + "'");
        config_.show->label_take(id, label);
        it->label = label;
    }
    hub_.publish("takes", {{"takes", takes()}});
}

void LiveSession::delete_take(const std::string& id) {
    if (!config_.show) throw InputError("takes are kept by kinedex show only");
    {
        const std::lock_guard lock(mutex_);
        const auto it = std::find_if(examples_.begin(), examples_.end(), [&](const Example& e) { return e.id == id; });
        if (it == examples_.end()) throw InputError("no take '" + id + "'");
        config_.show->delete_take(id);
        examples_.erase(it);
    }
    hub_.publish("takes", {{"takes", takes()}});
}

void LiveSession::set_sensitivity(const std::string& name, double factor) {
    if (!(factor >= kMinSensitivity && factor <= kMaxSensitivity))
        throw InputError(fmt::format("a sensitivity is from {:g} to {:g}", kMinSensitivity, kMaxSensitivity));
    {
        const std::lock_guard lock(mutex_);
        if (std::none_of(patterns_.begin(), patterns_.end(), [&](const Pattern& p) { return p.name == name; }))
            throw InputError("no pattern named '" + name + "'");
        sensitivity_[name] = factor;
    }
    swap_in();
}

std::vector<std::string> LiveSession::names() const {
    const std::lock_guard lock(mutex_);
    std::vector<std::string> out;
    for (const Pattern& p : patterns_) out.push_back(p.name);
    return out;
}

std::map<std::string, PatternOsc> LiveSession::file_routes() const {
    const std::lock_guard lock(mutex_);
    return file_routes_;
}

std::map<std::string, PatternMidi> LiveSession::file_midi() const {
    const std::lock_guard lock(mutex_);
    return file_midi_;
}

std::pair<Pattern, int> LiveSession::pattern_at(const std::string& name) const {
    const std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < patterns_.size(); ++i)
        if (patterns_[i].name == name) return {patterns_[i], static_cast<int>(i)};
    throw InputError("no pattern named '" + name + "'");
}

nlohmann::json LiveSession::learn(const std::string& label) {
    // The examples (shared, never changed once kept) are taken under the lock and learned
    // from without it: the page's requests, the viewer and the recording go on meanwhile.
    if (!is_valid_name(label)) throw InputError(std::string("a label is a name: ") + kNameRule);
    std::vector<Example> kept;
    stream::StreamSetup setup;
    {
        const std::lock_guard lock(mutex_);
        kept = examples_;
        setup = setup_;
    }
    std::vector<std::vector<PatternCode>> examples, negatives;
    const int k = decimation_for(setup.fps);
    // Other labels' recordings are the negatives. The set is the 31 even without them (not
    // learn's default then): the stream computes the 39 only when a file needs them, so a
    // template in them would start cold (run_stream), and one performer's own takes carry
    // over better in the 31 (docs/design.md, "Examples alone").
    for (const Example& e : kept)
        if (!e.label.empty())  // an unlabelled take is neither
            (e.label == label ? examples : negatives).push_back(decimate(compute_features(*e.poses, setup.units), k));
    if (examples.empty()) throw InputError("no example labelled '" + label + "' has been recorded");
    Pattern p = learn_template(label, examples, negatives, PatternFeatures::relational31);
    p.examples.assign(examples.size(), "recorded from " + stream_name());
    const float threshold = p.motion_template()->threshold;
    const PatternFeatures features = p.motion_template()->features;
    const std::string file = config_.show ? config_.show->write_pattern(p) : "";
    {
        const std::lock_guard lock(mutex_);
        std::erase_if(patterns_, [&](const Pattern& q) { return q.name == label; });
        patterns_.push_back(std::move(p));
    }
    const bool swapped = swap_in();
    nlohmann::json out = {{"pattern", label},
                          {"examples", examples.size()},
                          {"negatives", negatives.size()},
                          {"threshold", threshold},
                          {"features", feature_set_name(features)},
                          {"live", swapped}};
    if (!file.empty()) out["file"] = file;
    if (examples.size() == 1)
        out["warning"] = "learned from one example: other performers (or you, another day) may miss it";
    return out;
}

std::string LiveSession::pattern_json(const std::string& name) const {
    const std::lock_guard lock(mutex_);
    for (const Pattern& p : patterns_)
        if (p.name == name) return pattern_to_json(p);
    throw InputError("no pattern named '" + name + "'");
}

}  // namespace kinedex::cli
