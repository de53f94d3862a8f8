// Triggers (and the continuous outputs) as MIDI through RtMidi (docs/midi.md): per
// pattern a cue, a note on at the trigger and its note off `length_s` later, and, when the
// cue names a CC, the pattern's continuous progress (0 to 1) as that controller's value
// (0 to 127). Out of a virtual port (`kinedex` by default) or into a port that exists,
// over JACK or ALSA.
//
// The sends happen on a thread of the sink's own, which also keeps the note offs: it
// wakes at the earliest one due, so a note ends on time with no later trigger, tick or
// end of stream to carry it. The sink thread hands it each message through a bounded
// lock-free queue (no allocation, no lock); a full queue drops the message and counts it.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "kinedex/stream/sink.hpp"

namespace kinedex::stream {

// What one pattern sends.
struct MidiCue {
    int channel = 1;        // 1-16
    int note = 60;          // 0-127
    int velocity = 100;     // 0-127
    double length_s = 0.2;  // the note on to its note off, seconds (> 0)
    std::optional<int> cc;  // 0-127: the controller that carries the pattern's progress
};

// Which MIDI system carries the messages. automatic: JACK when a JACK server runs (the one
// JACK_DEFAULT_SERVER names, or the default), else ALSA when /dev/snd/seq exists.
enum class MidiApi { automatic, jack, alsa };
inline constexpr std::string_view kMidiApiNames[] = {"auto", "jack", "alsa"};
std::optional<MidiApi> parse_midi_api(std::string_view name);
std::string_view midi_api_name(MidiApi api);

struct MidiOptions {
    // A virtual port of this name (others connect to it), or, with virtual_port false, the
    // existing port of this name (or the one port whose name contains it) to connect to.
    std::string port = "kinedex";
    bool virtual_port = true;
    MidiCue default_cue;                         // patterns without their own
    bool only_cued = false;                      // patterns without their own send nothing (a show's)
    std::map<std::string, MidiCue> per_pattern;  // by pattern name
    MidiApi api = MidiApi::automatic;
};

inline constexpr double kMaxMidiNoteSeconds = 3600.0;
// Throws Error naming the field ("WHERE.note must be a whole number from 0 to 127, got 200")
// for a channel outside 1-16, a note, velocity or CC outside 0-127, a length not above 0
// (or above kMaxMidiNoteSeconds). `where` names the cue ("default_cue", "per_pattern.wave").
void check_midi_cue(const MidiCue& cue, const std::string& where);
// Every cue, and a non-empty port name.
void check_midi_options(const MidiOptions& options);

// What `api` comes to on this machine now: itself, or for automatic the API that the rule
// above picks. Throws Error when neither JACK nor ALSA can be used.
MidiApi resolve_midi_api(MidiApi api);

class MidiSink final : public Sink {
public:
    // Messages waiting for the MIDI thread at most; past it a message is dropped (and
    // counted), the sink thread never waits.
    static constexpr std::size_t kQueueCapacity = 1024;
    // Checks the options (check_midi_options), picks the API (resolve_midi_api) and opens
    // the port: throws Error naming what failed (no such port: the ports there are).
    // on_error, when given, hears of failed sends and dropped messages (the first, then at
    // most one line a second), on the MIDI thread.
    explicit MidiSink(MidiOptions options, std::function<void(const std::string&)> on_error = {});
    // Ends every note still on, then closes the port.
    ~MidiSink() override;
    MidiSink(const MidiSink&) = delete;
    MidiSink& operator=(const MidiSink&) = delete;

    void trigger(const Trigger& t, const Pattern& p, double latency_us) override;
    void continuous(const Continuous& c, std::span<const Pattern> patterns) override;
    void patterns_changed(std::span<const Pattern> patterns) override;
    // Every CC this run moved back to 0 (a show disarmed).
    void rest() override;
    // Ends every note still on at once (a stream stopped by Ctrl-C falls silent at once)
    // and sets every CC this run moved back to 0.
    void finish(const Summary& s) override;

    MidiApi api() const;              // jack or alsa
    const std::string& port() const;  // the port opened: the virtual port's name, or the one connected to
    std::int64_t sent() const;        // messages sent (the MIDI thread's count)
    std::int64_t dropped() const;     // messages the full queue refused

    // The cue a pattern of this name sends (with only_cued, a pattern without one of its
    // own sends nothing, though this names the default).
    const MidiCue& cue_for(const std::string& pattern) const;
    // From now on these cues (checked as the constructor's), the port kept open: a show
    // changes a pattern's cue without its receivers losing the port. Every CC this run
    // moved goes back to 0 first. Not while trigger, continuous or patterns_changed runs:
    // the caller keeps them apart (ArmedSinks::set_sinks' `under_lock` does). Allocates: not per frame.
    void set_cues(MidiCue default_cue, std::map<std::string, MidiCue> per_pattern, bool only_cued);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace kinedex::stream
