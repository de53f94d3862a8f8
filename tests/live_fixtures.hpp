// Shared by the live-input tests: a Unity T-pose, a port that records what a source
// delivers, and OSC packets written by hand (an encoder independent of the decoder's, for
// the layouts other senders use: nested bundles, integer arguments, extra arguments).
#pragma once
#include <sys/types.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "kinedex/sim/vmc_performer.hpp"
#include "kinedex/stream/source.hpp"

namespace kinedex::test {

// A Unity avatar in a T-pose, facing +Z, its left at -X (Unity's axes), metres.
sim::VmcFramePoses unity_t_pose();

// Records what a source delivers.
class CapturePort final : public stream::FramePort {
public:
    bool try_push(stream::SkeletonFrame& f) override { return push_wait(f); }
    bool push_wait(stream::SkeletonFrame& f) override {
        std::lock_guard lock(mutex_);
        frames_.push_back(f);
        return true;
    }
    std::vector<stream::SkeletonFrame> frames() const {
        std::lock_guard lock(mutex_);
        return frames_;
    }
    std::size_t size() const {
        std::lock_guard lock(mutex_);
        return frames_.size();
    }

private:
    mutable std::mutex mutex_;
    std::vector<stream::SkeletonFrame> frames_;
};

// Runs a source into a capture until `count` frames came (or `patience` passed).
std::vector<stream::SkeletonFrame> capture(stream::Source& source, std::size_t count,
                                           std::chrono::milliseconds patience = std::chrono::seconds(10));

// The events a source reports, kept in order (thread-safe).
struct EventLog {
    mutable std::mutex mutex;
    std::vector<stream::SourceEvent> events;
    void attach(stream::Source& source);
    std::vector<std::string> kinds() const;
    int count(const std::string& kind) const;
    std::string detail_of(const std::string& kind) const;  // the last one's
};

// OSC 1.0 written by hand: a message's arguments, and bundles of messages and bundles.
using OscArgument = std::variant<float, std::int32_t, std::string>;
std::vector<std::uint8_t> osc_message(const std::string& address, const std::vector<OscArgument>& arguments);
std::vector<std::uint8_t> osc_bundle(const std::vector<std::vector<std::uint8_t>>& elements);
// /VMC/Ext/Bone/Pos (name, 3 position and 4 rotation floats).
std::vector<std::uint8_t> vmc_bone(const std::string& name, const UnityPose& pose);

// A counter of a source by name (-1 when it has none of that name).
std::int64_t counter(const stream::Source& source, const std::string& name);

// Counts frames without allocating.
class CountingPort final : public stream::FramePort {
public:
    bool try_push(stream::SkeletonFrame& f) override {
        count.fetch_add(1);
        if (f.performer >= 0 && f.performer < stream::kMaxPerformers)
            of[static_cast<std::size_t>(f.performer)].fetch_add(1);
        return true;
    }
    bool push_wait(stream::SkeletonFrame& f) override { return try_push(f); }
    std::atomic<std::int64_t> count{0};
    std::array<std::atomic<std::int64_t>, stream::kMaxPerformers> of{};  // by SkeletonFrame::performer
};

// A source already past its waiting (frame 0 sent) run into a CountingPort while
// send(i) sends frames 1 to count - 1, 200 us apart, and frame 140 again after 149 (late:
// skipped). Counts the heap allocations from the second frame delivered (the "connected"
// report and the start of the run done) until `count` frames came or 5 s passed.
struct RunAllocations {
    std::int64_t frames = 0;
    std::uint64_t allocations = 0;
    std::array<std::int64_t, stream::kMaxPerformers> frames_of{};  // by performer
};
RunAllocations allocations_while_running(stream::Source& source, std::size_t count,
                                         const std::function<void(std::size_t)>& send);

// ---- the CLI's live commands, run as processes ----

// A port nobody uses now (the kernel's choice for a loopback socket of `type`, bound to 0).
int free_local_port(int type);

// A kinedex process in the background: stdout and stderr to files, stdin from /dev/null or
// a pipe the test writes. Ctrl-C ends it when it is dropped still running.
class KinedexProcess {
public:
    explicit KinedexProcess(const std::string& args, bool piped_stdin = false);
    ~KinedexProcess();
    KinedexProcess(const KinedexProcess&) = delete;
    KinedexProcess& operator=(const KinedexProcess&) = delete;
    void write_line(const std::string& line) const;
    // Ctrl-C, then the exit status (-1: it did not exit).
    int interrupt();
    int wait();
    pid_t pid() const { return pid_; }
    std::string out() const;
    std::string err() const;

private:
    pid_t pid_ = -1;
    int stdin_ = -1;
    bool waited_ = false;
    std::filesystem::path out_, err_;
};

// Waits until a socket of `type` is bound to `port` (a TCP one listening: a server's), so
// that what is sent next reaches the process that bound it; a test failure naming the port
// when 20 s passed first.
void expect_listening(int port, int type);
// Waits until `receiver` has read all that was sent to it (its senders have ended), so that
// Ctrl-C loses nothing of it; a test failure when 20 s passed first.
void expect_all_read(const KinedexProcess& receiver);

// What `stream --json` and `replay --json` print: triggers, events and the summary.
struct StreamedTrigger {
    std::string name;
    long frame;
    std::string performer;  // with several performers in the stream; else empty
};
struct StreamedLines {
    std::vector<StreamedTrigger> triggers;
    std::vector<std::string> events;
    nlohmann::json summary;
};
StreamedLines parse_json_lines(const std::string& text);

// The network sources' command-line tests (xsens, rokoko, natnet): a sim session made once
// in `folder`; patterns learned from sim performer 3's labelled actions (kSimActions), made
// once there (the pattern files' paths, each after a space); `kinedex replay`'s JSON lines of
// a clip with those patterns, as fast as it goes.
inline constexpr const char* kSimActions[] = {"wave", "clap", "kick_left", "squat", "jump", "punch"};
std::string sim_session(const std::filesystem::path& folder, const std::string& name, int seed, int seconds);
std::string sim_action_patterns(const std::filesystem::path& folder);
StreamedLines replay_lines(const std::string& clip, const std::string& patterns);

// `kinedex stream --device SCHEME:PORT<device_options>` with the patterns while `kinedex send
// --to SCHEME:127.0.0.1:PORT CLIP <send_options>` plays into it (a listener's scheme: xsens,
// rokoko); the stream's JSON lines once the sending ended.
StreamedLines stream_while_sending(const std::string& scheme, const std::string& patterns, const std::string& clip,
                                   const std::string& send_options, const std::string& device_options = "");
// The same for a source that is a client (natnet): `kinedex send` serves first, as the
// tracker's software is up before its clients, and ends with the clip; the stream connects.
StreamedLines stream_while_serving(const std::string& scheme, const std::string& patterns, const std::string& clip,
                                   const std::string& send_options);

// A real clip for the network sources' command-line tests: a pattern ("kick") learned in
// `folder` from four of HDM05 actor bd's front kicks (its path after a space, as patterns),
// and the fifth kick to send. The clip is empty when the data lacks it (a test failure).
struct KickClip {
    std::string clip, patterns;
};
KickClip hdm05_kick(const std::filesystem::path& folder);

// The stream's triggers against replay's: each within `frames` of one of the same name,
// both ways.
void expect_same_triggers(const std::vector<StreamedTrigger>& want, const std::vector<StreamedTrigger>& got,
                          int frames);

}  // namespace kinedex::test
