#include "kinedex/stream/midi_sink.hpp"

#include <RtMidi.h>
#include <fmt/format.h>
#include <jack/jack.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/pattern.hpp"

namespace kinedex::stream {

std::optional<MidiApi> parse_midi_api(std::string_view name) {
    for (std::size_t i = 0; i < std::size(kMidiApiNames); ++i)
        if (kMidiApiNames[i] == name) return static_cast<MidiApi>(i);
    return std::nullopt;
}

std::string_view midi_api_name(MidiApi api) {
    return kMidiApiNames[static_cast<int>(api)];
}

void check_midi_cue(const MidiCue& cue, const std::string& where) {
    auto in_range = [&](const char* field, int value, int lo, int hi) {
        if (value < lo || value > hi)
            throw Error(fmt::format("MIDI cue {}.{} must be from {} to {}, got {}", where, field, lo, hi, value));
    };
    in_range("channel", cue.channel, 1, 16);
    in_range("note", cue.note, 0, 127);
    in_range("velocity", cue.velocity, 0, 127);
    if (cue.cc) in_range("cc", *cue.cc, 0, 127);
    if (!(cue.length_s > 0 && cue.length_s <= kMaxMidiNoteSeconds))
        throw Error(fmt::format("MIDI cue {}.length_s must be above 0 and at most {:g} seconds, got {:g}", where,
                                kMaxMidiNoteSeconds, cue.length_s));
}

void check_midi_options(const MidiOptions& options) {
    if (options.port.empty()) throw Error("MIDI options: port is empty");
    check_midi_cue(options.default_cue, "default_cue");
    for (const auto& [name, cue] : options.per_pattern) check_midi_cue(cue, "per_pattern." + name);
}

namespace {

void silent(const char*) {}

// Whether a JACK server answers (JACK_DEFAULT_SERVER's, or the default one), asked without
// starting one and without libjack's complaints on stderr when none runs.
bool jack_server_runs() {
    jack_set_error_function(silent);
    jack_set_info_function(silent);
    jack_status_t status{};
    jack_client_t* client = jack_client_open("kinedex-probe", JackNoStartServer, &status);
    if (client) jack_client_close(client);
    jack_set_error_function(nullptr);  // libjack's own again
    jack_set_info_function(nullptr);
    return client != nullptr;
}

bool alsa_sequencer_exists() {
    return ::access("/dev/snd/seq", F_OK) == 0;
}

constexpr int kChannels = 16, kNotes = 128;

// One message for the MIDI thread: MIDI bytes, or an order.
struct Message {
    enum class Kind : std::uint8_t { bytes, end_notes, stop };
    Kind kind = Kind::bytes;
    std::uint8_t size = 0;
    std::array<unsigned char, 3> data{};
    std::int64_t length_ns = 0;  // a note on: its note off this long after it went out
};

std::int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

}  // namespace

MidiApi resolve_midi_api(MidiApi api) {
    switch (api) {
        case MidiApi::jack:
            if (!jack_server_runs())
                throw Error("MIDI over JACK: no JACK server runs (start jackd; JACK_DEFAULT_SERVER names another)");
            return api;
        case MidiApi::alsa:
            if (!alsa_sequencer_exists())
                throw Error("MIDI over ALSA: there is no ALSA sequencer (/dev/snd/seq; modprobe snd-seq)");
            return api;
        case MidiApi::automatic:
            break;
    }
    if (jack_server_runs()) return MidiApi::jack;
    if (alsa_sequencer_exists()) return MidiApi::alsa;
    throw Error(
        "MIDI: no JACK server runs and there is no ALSA sequencer (/dev/snd/seq): start jackd, or load snd-seq");
}

struct MidiSink::Impl {
    MidiOptions options;
    std::function<void(const std::string&)> on_error;
    MidiApi api = MidiApi::automatic;
    std::string port;
    std::unique_ptr<RtMidiOut> out;
    // RtMidi's complaints while the port is being opened (each is fatal then).
    bool setting_up = true;
    std::string setup_error;

    boost::lockfree::spsc_queue<Message, boost::lockfree::capacity<kQueueCapacity>> queue;
    // Wakes the MIDI thread: the sink thread adds to it after each message; the MIDI thread
    // sleeps on it in ppoll until the next note off is due (libstdc++ 12's timed semaphore
    // wait wakes late: docs/design.md).
    int wake = -1;
    ~Impl() {
        if (wake >= 0) ::close(wake);
    }
    std::atomic<std::int64_t> sent{0}, dropped{0};

    // The MIDI thread's: per channel and note, when its note off is due (0: not on).
    std::array<std::int64_t, kChannels * kNotes> off_due{};
    int sounding = 0;
    std::int64_t failed_since_report = 0, dropped_reported = 0;
    std::int64_t last_report_ns = std::numeric_limits<std::int64_t>::min() / 2;

    // The sink thread's: per pattern (in the pipeline's order) its CC (-1: none), the
    // cue's channel, and the value last sent (-1: none yet).
    std::vector<int> cc_of, cc_channel, cc_sent;
    bool cc_known = false;

    std::thread thread;

    static void rtmidi_error(RtMidiError::Type, const std::string& text, void* self) {
        auto* impl = static_cast<Impl*>(self);
        if (impl->setting_up) {
            if (impl->setup_error.empty()) impl->setup_error = text;
            return;
        }
        ++impl->failed_since_report;
        impl->report(text);
    }

    void check_setup(const char* what) {
        if (setup_error.empty()) return;
        throw Error(fmt::format("MIDI over {}: {}: {}", midi_api_name(api), what, setup_error));
    }

    void open() {
        const RtMidi::Api rt = api == MidiApi::jack ? RtMidi::UNIX_JACK : RtMidi::LINUX_ALSA;
        try {
            out = std::make_unique<RtMidiOut>(rt, "kinedex");
        } catch (const RtMidiError& e) {
            throw Error(fmt::format("MIDI over {}: cannot open a client: {}", midi_api_name(api), e.getMessage()));
        }
        out->setErrorCallback(&Impl::rtmidi_error, this);
        if (options.virtual_port) {
            out->openVirtualPort(options.port);
            check_setup("cannot open the virtual port");
            port = options.port;
            return;
        }
        const unsigned count = out->getPortCount();
        std::vector<std::string> names;
        for (unsigned i = 0; i < count; ++i) names.push_back(out->getPortName(i));
        check_setup("cannot list the ports");
        std::vector<unsigned> matches;
        for (unsigned i = 0; i < count; ++i)
            if (names[i] == options.port) matches = {i};
        if (matches.empty())
            for (unsigned i = 0; i < count; ++i)
                if (names[i].find(options.port) != std::string::npos) matches.push_back(i);
        if (matches.size() != 1) {
            std::string listed;
            for (const auto& n : names) listed += (listed.empty() ? "'" : ", '") + n + "'";
            throw Error(fmt::format("MIDI over {}: {} port named '{}' (the ports: {})", midi_api_name(api),
                                    matches.empty() ? "no" : "more than one", options.port,
                                    listed.empty() ? "none" : listed));
        }
        out->openPort(matches[0], "kinedex");
        check_setup("cannot connect to the port");
        port = names[matches[0]];
    }

    // The first failure at once, then at most one line a second with the count.
    void report(const std::string& why) {
        const std::int64_t now = now_ns();
        const std::int64_t dropped_now = dropped.load(std::memory_order_relaxed);
        const bool first = failed_since_report == 1 || (dropped_reported == 0 && dropped_now > 0);
        if (!on_error || !(first || now - last_report_ns >= 1'000'000'000)) return;
        std::string line = fmt::format("MIDI to {}:", port);
        if (failed_since_report > 0)
            line +=
                fmt::format(" {} failed send{} ({})", failed_since_report, failed_since_report == 1 ? "" : "s", why);
        if (dropped_now > dropped_reported)
            line += fmt::format(" {} message{} dropped (queue full)", dropped_now - dropped_reported,
                                dropped_now - dropped_reported == 1 ? "" : "s");
        on_error(line);
        failed_since_report = 0;
        dropped_reported = dropped_now;
        last_report_ns = now;
    }

    void send(const unsigned char* data, std::size_t size) {
        out->sendMessage(data, size);
        sent.fetch_add(1, std::memory_order_relaxed);
    }

    void note_off(int slot) {
        const unsigned char off[3] = {static_cast<unsigned char>(0x80 | slot / kNotes),
                                      static_cast<unsigned char>(slot % kNotes), 0};
        send(off, 3);
        off_due[slot] = 0;
        --sounding;
    }

    void end_notes(std::int64_t until_ns) {
        for (int slot = 0; slot < kChannels * kNotes && sounding > 0; ++slot)
            if (off_due[slot] != 0 && off_due[slot] <= until_ns) note_off(slot);
    }

    void handle(const Message& m) {
        if (m.kind == Message::Kind::end_notes) return end_notes(std::numeric_limits<std::int64_t>::max());
        if (m.length_ns > 0) {
            // A note on: a note still on (the same note again before its end) ends first.
            const int slot = (m.data[0] & 0x0f) * kNotes + m.data[1];
            if (off_due[slot] != 0) note_off(slot);
            send(m.data.data(), m.size);
            off_due[slot] = now_ns() + m.length_ns;
            ++sounding;
            return;
        }
        send(m.data.data(), m.size);
    }

    std::int64_t next_due() const {
        std::int64_t due = std::numeric_limits<std::int64_t>::max();
        if (sounding > 0)
            for (std::int64_t d : off_due)
                if (d != 0) due = std::min(due, d);
        return due;
    }

    // Until a message comes or `due` (steady nanoseconds) passes.
    void sleep_until(std::int64_t due) const {
        pollfd p{wake, POLLIN, 0};
        if (due == std::numeric_limits<std::int64_t>::max()) {
            ::ppoll(&p, 1, nullptr, nullptr);
        } else {
            const std::int64_t left = std::max<std::int64_t>(0, due - now_ns());
            const timespec timeout{static_cast<time_t>(left / 1'000'000'000), static_cast<long>(left % 1'000'000'000)};
            ::ppoll(&p, 1, &timeout, nullptr);
        }
        std::uint64_t count = 0;
        [[maybe_unused]] const auto n = ::read(wake, &count, sizeof count);  // none: EAGAIN
    }

    void ring() const {
        const std::uint64_t one = 1;
        [[maybe_unused]] const auto n = ::write(wake, &one, sizeof one);
    }

    void run() {
        for (;;) {
            sleep_until(next_due());
            Message m;
            bool stop = false;
            while (queue.pop(m)) {
                if (m.kind == Message::Kind::stop)
                    stop = true;
                else
                    handle(m);
            }
            end_notes(now_ns());
            if (dropped.load(std::memory_order_relaxed) > dropped_reported) report("");
            if (stop) {
                end_notes(std::numeric_limits<std::int64_t>::max());
                return;
            }
        }
    }

    void post(const Message& m) {
        if (!queue.push(m)) {
            dropped.fetch_add(1, std::memory_order_relaxed);
            return;
        }
        ring();
    }

    const MidiCue& cue_for(const std::string& name) const {
        const auto it = options.per_pattern.find(name);
        return it != options.per_pattern.end() ? it->second : options.default_cue;
    }

    bool sends(const std::string& name) const { return !options.only_cued || options.per_pattern.count(name) > 0; }

    void learn_ccs(std::span<const Pattern> patterns) {
        cc_of.assign(patterns.size(), -1);
        cc_channel.assign(patterns.size(), 1);
        cc_sent.assign(patterns.size(), -1);
        for (std::size_t i = 0; i < patterns.size(); ++i) {
            if (!sends(patterns[i].name)) continue;
            const MidiCue& c = cue_for(patterns[i].name);
            cc_of[i] = c.cc.value_or(-1);
            cc_channel[i] = c.channel;
        }
        cc_known = true;
    }

    // Every controller moved from 0 back to 0.
    void rest_ccs() {
        for (std::size_t i = 0; i < cc_sent.size(); ++i)
            if (cc_sent[i] > 0) {
                control(cc_channel[i], cc_of[i], 0);
                cc_sent[i] = 0;
            }
    }

    void control(int channel, int cc, int value) {
        Message m;
        m.size = 3;
        m.data = {static_cast<unsigned char>(0xb0 | (channel - 1)), static_cast<unsigned char>(cc),
                  static_cast<unsigned char>(value)};
        post(m);
    }
};

MidiSink::MidiSink(MidiOptions options, std::function<void(const std::string&)> on_error)
    : impl_(std::make_unique<Impl>()) {
    check_midi_options(options);
    impl_->options = std::move(options);
    impl_->on_error = std::move(on_error);
    impl_->api = resolve_midi_api(impl_->options.api);
    impl_->wake = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (impl_->wake < 0) throw Error("MIDI: cannot make an eventfd for the MIDI thread");
    impl_->open();
    impl_->setting_up = false;
    impl_->thread = std::thread([impl = impl_.get()] { impl->run(); });
}

MidiSink::~MidiSink() {
    Message stop;
    stop.kind = Message::Kind::stop;
    while (!impl_->queue.push(stop)) std::this_thread::yield();
    impl_->ring();
    impl_->thread.join();
    impl_->out.reset();  // JACK: waits (at most a second) for the last messages to go out
}

void MidiSink::trigger(const Trigger&, const Pattern& p, double) {
    if (!impl_->sends(p.name)) return;
    const MidiCue& cue = impl_->cue_for(p.name);
    Message m;
    m.size = 3;
    m.data = {static_cast<unsigned char>(0x90 | (cue.channel - 1)), static_cast<unsigned char>(cue.note),
              static_cast<unsigned char>(cue.velocity)};
    m.length_ns = std::max<std::int64_t>(1, std::llround(cue.length_s * 1e9));
    impl_->post(m);
}

void MidiSink::continuous(const Continuous& c, std::span<const Pattern> patterns) {
    // Several performers: a CC carries the first one's progress (docs/midi.md, "Several
    // performers"): two bodies' progress on one controller would jump between them.
    if (c.performer_index != 0) return;
    Impl& s = *impl_;
    if (!s.cc_known || s.cc_of.size() != patterns.size()) s.learn_ccs(patterns);
    for (std::size_t i = 0; i < patterns.size(); ++i) {
        if (s.cc_of[i] < 0) continue;
        const int value = std::clamp(static_cast<int>(std::lround(c.patterns[i].progress * 127.0f)), 0, 127);
        if (value == s.cc_sent[i]) continue;
        s.control(s.cc_channel[i], s.cc_of[i], value);
        s.cc_sent[i] = value;
    }
}

void MidiSink::patterns_changed(std::span<const Pattern> patterns) {
    impl_->rest_ccs();
    impl_->learn_ccs(patterns);
}

void MidiSink::rest() {
    impl_->rest_ccs();
}

void MidiSink::finish(const Summary&) {
    Message end;
    end.kind = Message::Kind::end_notes;
    impl_->post(end);
    impl_->rest_ccs();
}

MidiApi MidiSink::api() const {
    return impl_->api;
}
const std::string& MidiSink::port() const {
    return impl_->port;
}
std::int64_t MidiSink::sent() const {
    return impl_->sent.load(std::memory_order_relaxed);
}
std::int64_t MidiSink::dropped() const {
    return impl_->dropped.load(std::memory_order_relaxed);
}
const MidiCue& MidiSink::cue_for(const std::string& pattern) const {
    return impl_->cue_for(pattern);
}

void MidiSink::set_cues(MidiCue default_cue, std::map<std::string, MidiCue> per_pattern, bool only_cued) {
    MidiOptions checked = impl_->options;
    checked.default_cue = default_cue;
    checked.per_pattern = std::move(per_pattern);
    checked.only_cued = only_cued;
    check_midi_options(checked);
    impl_->rest_ccs();
    impl_->options = std::move(checked);
    impl_->cc_known = false;  // the CCs learned again at the next continuous tick
}

}  // namespace kinedex::stream
