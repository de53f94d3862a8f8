// The live page's session: a device (or a replayed file) through a pipeline that takes new
// patterns while it runs, the skeleton and features offered to a viewer thread that sends
// them to the pages at the display rate, triggers and every pattern's progress as they
// happen, and examples recorded from the stream, labelled and learned into a pattern that
// goes live without a restart.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "cli/event_hub.hpp"
#include "cli/options.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/show_folder.hpp"
#include "kinedex/stream/pipeline.hpp"

namespace kinedex::cli {

// A recording keeps at most its limit of the stream's time (a default, serve's
// --record-limit up to kMaxRecordSeconds): a forgotten one, or one of a replay far faster
// than real time, stops growing there. At most kMaxExamples are kept.
inline constexpr double kDefaultRecordSeconds = 60;
inline constexpr double kMaxRecordSeconds = 600;
inline constexpr std::size_t kMaxExamples = 100;

struct LiveConfig {
    std::string device;  // a device URI (cli/sources.hpp), or
    std::string replay;  // a motion file replayed at `speed` times its rate (0: as fast as it goes)
    double speed = 1;
    std::vector<std::string> pattern_files;
    MotionOptions motion;
    bool loop = false;       // a stream that ends is opened again
    double display_hz = 30;  // poses sent to the pages a second
    // The same for a replay as fast as it goes: its poses lie far apart in the motion, each
    // unrelated to the one before, and every one drawn costs the browser CPU that the
    // pipeline wants (docs/design.md, "A page beside a full-speed replay").
    double unpaced_display_hz = 5;
    bool unpaced() const { return !replay.empty() && speed == 0; }
    double pose_hz() const { return unpaced() ? unpaced_display_hz : display_hz; }  // what the pages get
    double continuous_hz = 30;
    double record_limit_s = kDefaultRecordSeconds;
    // Sinks of the pipeline beside the page's (a show's outputs), not owned.
    std::vector<stream::Sink*> sinks{};
    // A show's folder (not owned), else none: its takes are the examples (every recording
    // kept there, a label optional) and what is learned is written to its patterns/.
    const ShowFolder* show = nullptr;
};

class LiveSession {
public:
    // Reads the pattern files (InputError for a bad one); nothing runs until start().
    LiveSession(LiveConfig config, EventHub& hub);
    ~LiveSession();
    // Opens the stream and runs it on threads of its own until `stop` (or destruction).
    void start(std::stop_token stop);

    // From the HTTP threads.
    nlohmann::json state() const;  // patterns, recording, examples, the stream's rate, the last summary
    // InputError when a recording is under way already (one at a time, the same for every
    // page: each hears of it as a "recording" event).
    void record_start();
    // The recording so far as an example of `label` (a name: http_guard.hpp); InputError
    // when none is under way or it is too short. With a show, `label` may be empty (an
    // unlabelled take, labelled later) and the take is kept in its takes/.
    nlohmann::json record_stop(const std::string& label);
    // With a show: its takes (id, label, frames, seconds), relabelled, deleted.
    nlohmann::json takes() const;
    void label_take(const std::string& id, const std::string& label);
    void delete_take(const std::string& id);
    // A pattern's threshold times `factor` in the running stream (kMinSensitivity to
    // kMaxSensitivity; 1: as learned), swapped in at once.
    void set_sensitivity(const std::string& name, double factor);
    // The patterns' names in the pipeline's order, and the routes their files give.
    std::vector<std::string> names() const;
    std::map<std::string, PatternOsc> file_routes() const;
    std::map<std::string, PatternMidi> file_midi() const;  // their files' "midi" fields
    // A copy of the pattern and its index in the pipeline; InputError when there is none.
    std::pair<Pattern, int> pattern_at(const std::string& name) const;
    // A motion template learned from the examples labelled `label` (the others as
    // negatives), swapped into the running pipeline in place of any pattern of that name.
    nlohmann::json learn(const std::string& label);
    std::string pattern_json(const std::string& name) const;  // InputError when there is none

private:
    struct Example {
        std::string id;  // the show's take, else empty
        std::string label;
        std::shared_ptr<const Poses> poses;  // shared: learn() reads them without the lock
    };
    void run_stream(std::stop_token stop);
    void view(std::stop_token stop);
    void record(const stream::PoseSample& s);    // under mutex_
    std::vector<Pattern> live_patterns() const;  // under mutex_: patterns_ at their sensitivities
    bool swap_in();                              // live_patterns() into the running pipeline
    void publish_recording();                    // under mutex_
    const std::string& stream_name() const { return config_.replay.empty() ? config_.device : config_.replay; }

    LiveConfig config_;
    EventHub& hub_;
    stream::PoseTap tap_;
    mutable std::mutex mutex_;  // everything below; never taken on the per-frame thread
    std::vector<Pattern> patterns_;
    std::map<std::string, PatternOsc> file_routes_;  // by pattern name
    std::map<std::string, PatternMidi> file_midi_;   // by pattern name
    std::map<std::string, double> sensitivity_;      // by pattern name; absent: 1
    stream::Pipeline* pipeline_ = nullptr;           // while a run is under way
    stream::Source* source_ = nullptr;               // likewise: its source
    stream::StreamSetup setup_;                      // the first performer's (what is recorded and learned is its)
    std::vector<std::string> performers_;            // several performers' names; empty with one
    bool have_setup_ = false, recording_ = false, recording_full_ = false;
    Poses recording_poses_;
    std::int64_t recording_next_ = -1;  // the next frame number expected while recording
    std::vector<Example> examples_;
    nlohmann::json summary_;  // the last finished run's (null before)
    std::int64_t runs_ = 0;   // runs finished (a loop's passes)
    std::jthread stream_thread_, view_thread_;
};

}  // namespace kinedex::cli
