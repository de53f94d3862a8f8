// MIDI out (stream/midi_sink.hpp) against a JACK server of the test's own and a JACK MIDI
// receiver written with libjack (tests/jack_fixtures.hpp): the bytes, and the note offs'
// timing in the server's frames. And the cues' checks, and a pattern file's "midi" field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <thread>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/pattern.hpp"
#include "kinedex/stream/midi_sink.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/jack_fixtures.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

using namespace std::chrono_literals;
using stream::MidiCue;
using stream::MidiOptions;
using stream::MidiSink;
using Received = JackMidiReceiver::Message;

// The message of the Error `f` throws ("" when none).
std::string what_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

std::string cue_error(const MidiCue& c) {
    return what_of([&] { stream::check_midi_cue(c, "per_pattern.wave"); });
}

TEST(MidiCue, EachFieldIsCheckedInItsRangeAndNamed) {
    EXPECT_EQ(cue_error({}), "");
    EXPECT_EQ(cue_error({16, 127, 127, 0.001, 127}), "");
    EXPECT_EQ(cue_error({1, 0, 0, 3600, 0}), "");
    const std::pair<MidiCue, const char*> bad[] = {
        {{0, 60, 100, 0.2, {}}, "per_pattern.wave.channel must be from 1 to 16, got 0"},
        {{17, 60, 100, 0.2, {}}, "per_pattern.wave.channel must be from 1 to 16, got 17"},
        {{1, 128, 100, 0.2, {}}, "per_pattern.wave.note must be from 0 to 127, got 128"},
        {{1, -1, 100, 0.2, {}}, "per_pattern.wave.note must be from 0 to 127, got -1"},
        {{1, 60, 200, 0.2, {}}, "per_pattern.wave.velocity must be from 0 to 127, got 200"},
        {{1, 60, 100, 0.2, 128}, "per_pattern.wave.cc must be from 0 to 127, got 128"},
        {{1, 60, 100, 0, {}}, "per_pattern.wave.length_s must be above 0"},
        {{1, 60, 100, -1, {}}, "per_pattern.wave.length_s must be above 0"},
        {{1, 60, 100, std::nan(""), {}}, "per_pattern.wave.length_s must be above 0"},
        {{1, 60, 100, 4000, {}}, "per_pattern.wave.length_s must be above 0 and at most 3600"},
    };
    for (const auto& [cue, message] : bad) EXPECT_NE(cue_error(cue).find(message), std::string::npos) << message;
}

TEST(MidiCue, OptionsCheckEveryCueAndThePort) {
    MidiOptions o;
    o.per_pattern["clap"] = {1, 60, 100, 0.2, 300};
    EXPECT_NE(what_of([&] { stream::check_midi_options(o); }).find("per_pattern.clap.cc"), std::string::npos);
    o.per_pattern.clear();
    o.default_cue.channel = 20;
    EXPECT_NE(what_of([&] { stream::check_midi_options(o); }).find("default_cue.channel"), std::string::npos);
    o.default_cue.channel = 1;
    o.port.clear();
    EXPECT_NE(what_of([&] { stream::check_midi_options(o); }).find("port is empty"), std::string::npos);
    // The sink refuses them before it opens anything.
    EXPECT_THROW(MidiSink{o}, Error);
}

// A motion-template pattern file with `midi` as its "midi" field.
std::string pattern_with_midi(const std::string& midi) {
    return R"({"format": "kinedex-pattern", "version": 1, "name": "wave", "kind": "motion_template",
      "feature_set": "relational31", "template": [[0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]],
      "threshold": 0.1, "duration_s": [0.1, 2], "midi": )" +
           midi + "}";
}

TEST(PatternMidi, AFileSetsTheFieldsItNames) {
    const PatternFile f =
        pattern_file_from_json("w.json", pattern_with_midi(R"({"note": 72, "channel": 10, "cc": 7})"));
    ASSERT_TRUE(f.midi);
    EXPECT_EQ(f.midi->note, 72);
    EXPECT_EQ(f.midi->channel, 10);
    EXPECT_EQ(f.midi->cc, 7);
    EXPECT_FALSE(f.midi->velocity);
    EXPECT_FALSE(f.midi->length_s);
    const PatternFile all = pattern_file_from_json(
        "w.json", pattern_with_midi(R"({"note": 0, "channel": 16, "velocity": 127, "length_s": 1.5, "cc": 0})"));
    EXPECT_EQ(all.midi->velocity, 127);
    EXPECT_EQ(all.midi->length_s, 1.5);
    EXPECT_FALSE(pattern_file_from_json("w.json", pattern_with_midi("null")).midi);
}

TEST(PatternMidi, ABadFieldIsRefusedByName) {
    const std::pair<const char*, const char*> bad[] = {
        {R"({"note": 128})", "w.json: field 'midi.note' must be a number from 0 to 127, got 128"},
        {R"({"note": 60.5})", "w.json: field 'midi.note' must be a whole number, got 60.5"},
        {R"({"channel": 0})", "field 'midi.channel' must be a number from 1 to 16, got 0"},
        {R"({"velocity": "loud"})", "field 'midi.velocity' must be a number from 0 to 127, got a string"},
        {R"({"cc": -3})", "field 'midi.cc' must be a number from 0 to 127"},
        {R"({"length_s": 0})", "field 'midi.length_s' must be above 0 seconds"},
        {R"({"length_s": -1})", "field 'midi.length_s' must be a number from 0 to 3600"},
        {R"({"velocty": 90})", "field 'midi.velocty' is not a MIDI cue's (channel, note, velocity, length_s, cc)"},
        {R"([60])", "field 'midi'"},
    };
    for (const auto& [midi, message] : bad) {
        const std::string e = what_of([&] { pattern_file_from_json("w.json", pattern_with_midi(midi)); });
        EXPECT_NE(e.find(message), std::string::npos) << midi << ": " << e;
    }
}

TEST(MidiApi, NamesAndTheRuleWithoutAServer) {
    EXPECT_EQ(stream::parse_midi_api("jack"), stream::MidiApi::jack);
    EXPECT_EQ(stream::parse_midi_api("alsa"), stream::MidiApi::alsa);
    EXPECT_EQ(stream::parse_midi_api("auto"), stream::MidiApi::automatic);
    EXPECT_FALSE(stream::parse_midi_api("coremidi"));
    // A server name nobody runs: JACK is not there.
    ::setenv("JACK_DEFAULT_SERVER", ("kinedex_nobody_" + std::to_string(::getpid())).c_str(), 1);
    EXPECT_NE(what_of([] { stream::resolve_midi_api(stream::MidiApi::jack); }).find("no JACK server runs"),
              std::string::npos);
    if (::access("/dev/snd/seq", F_OK) == 0) {
        EXPECT_EQ(stream::resolve_midi_api(stream::MidiApi::automatic), stream::MidiApi::alsa);
    } else {
        EXPECT_NE(what_of([] {
                      stream::resolve_midi_api(stream::MidiApi::automatic);
                  }).find("no JACK server runs and there is no ALSA sequencer (/dev/snd/seq)"),
                  std::string::npos);
        EXPECT_NE(what_of([] { stream::resolve_midi_api(stream::MidiApi::alsa); }).find("/dev/snd/seq"),
                  std::string::npos);
    }
    ::unsetenv("JACK_DEFAULT_SERVER");
}

// A server, a receiver on it, and JACK_DEFAULT_SERVER naming it (as RtMidi finds it).
class MidiOverJack : public ::testing::Test {
protected:
    void SetUp() override {
        KINEDEX_REQUIRE_JACKD();
        server_ = std::make_unique<JackServer>();
        ::setenv("JACK_DEFAULT_SERVER", server_->name().c_str(), 1);
        receiver_ = std::make_unique<JackMidiReceiver>(server_->name(), "receiver");
    }
    void TearDown() override { ::unsetenv("JACK_DEFAULT_SERVER"); }

    // A sink on a virtual port, connected to the receiver.
    std::unique_ptr<MidiSink> virtual_sink(MidiOptions o) {
        auto sink = std::make_unique<MidiSink>(std::move(o));
        const std::string port = receiver_->wait_for_output(sink->port(), 2s);
        EXPECT_NE(port, "");
        EXPECT_TRUE(receiver_->connect_from(port));
        std::this_thread::sleep_for(50ms);  // the connection made in the server's next cycles
        return sink;
    }

    // Waits until `n` messages came (or 3 s passed).
    std::vector<Received> wait_for(std::size_t n) {
        for (int i = 0; i < 300 && receiver_->count() < n; ++i) std::this_thread::sleep_for(10ms);
        return receiver_->messages();
    }

    double seconds_between(const Received& a, const Received& b) const {
        return (static_cast<double>(b.frame) - static_cast<double>(a.frame)) / receiver_->rate();
    }

    std::unique_ptr<JackServer> server_;
    std::unique_ptr<JackMidiReceiver> receiver_;
};

std::vector<Pattern> named(std::initializer_list<const char*> names) {
    std::vector<Pattern> out;
    for (const char* n : names) {
        Pattern p;
        p.name = n;
        out.push_back(std::move(p));
    }
    return out;
}

stream::Trigger trigger_of(int pattern, std::int64_t frame) {
    return {pattern, frame, frame / 120.0, 0, 0, {}};
}

constexpr double kPeriodSeconds = double(JackServer::kPeriod) / JackServer::kRate;

TEST_F(MidiOverJack, APickedAutomaticallyWhereAServerRuns) {
    EXPECT_EQ(stream::resolve_midi_api(stream::MidiApi::automatic), stream::MidiApi::jack);
    MidiSink sink(MidiOptions{});
    EXPECT_EQ(sink.api(), stream::MidiApi::jack);
    EXPECT_EQ(sink.port(), "kinedex");
    EXPECT_NE(receiver_->wait_for_output("kinedex", 2s), "");
}

TEST_F(MidiOverJack, ANoteOnAtTheTriggerAndItsNoteOffOnTimeWithNothingElseComing) {
    MidiOptions o;
    o.per_pattern["clap"] = {3, 64, 90, 0.25, {}};
    o.default_cue = {10, 36, 127, 0.1, {}};
    auto sink = virtual_sink(o);
    const auto patterns = named({"wave", "clap"});
    sink->trigger(trigger_of(1, 100), patterns[1], 0);
    const auto got = wait_for(2);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].size, 3);
    EXPECT_EQ(got[0].bytes, (std::array<std::uint8_t, 3>{0x92, 64, 90}));  // note on, channel 3
    EXPECT_EQ(got[1].bytes, (std::array<std::uint8_t, 3>{0x82, 64, 0}));   // its note off
    // Both go out at the start of a cycle: the length to within a period, and a little
    // for the machine's scheduling.
    EXPECT_NEAR(seconds_between(got[0], got[1]), 0.25, kPeriodSeconds + 0.01);
    sink->trigger(trigger_of(0, 200), patterns[0], 0);  // no cue of its own: the default
    const auto more = wait_for(4);
    ASSERT_EQ(more.size(), 4u);
    EXPECT_EQ(more[2].bytes, (std::array<std::uint8_t, 3>{0x99, 36, 127}));
    EXPECT_EQ(more[3].bytes, (std::array<std::uint8_t, 3>{0x89, 36, 0}));
    EXPECT_NEAR(seconds_between(more[2], more[3]), 0.1, kPeriodSeconds + 0.01);
    EXPECT_EQ(sink->sent(), 4);
    EXPECT_EQ(sink->dropped(), 0);
}

TEST_F(MidiOverJack, TheSameNoteAgainEndsTheFirstAndLastsItsOwnLength) {
    MidiOptions o;
    o.default_cue.length_s = 0.3;
    auto sink = virtual_sink(o);
    const auto patterns = named({"wave"});
    sink->trigger(trigger_of(0, 1), patterns[0], 0);
    std::this_thread::sleep_for(100ms);
    sink->trigger(trigger_of(0, 13), patterns[0], 0);
    const auto got = wait_for(4);
    ASSERT_EQ(got.size(), 4u);
    EXPECT_EQ(got[0].bytes[0], 0x90);
    EXPECT_EQ(got[1].bytes[0], 0x80);  // the first ends where the second starts
    EXPECT_EQ(got[2].bytes[0], 0x90);
    EXPECT_EQ(got[3].bytes[0], 0x80);
    EXPECT_EQ(got[1].frame, got[2].frame);
    EXPECT_NEAR(seconds_between(got[0], got[1]), 0.1, kPeriodSeconds + 0.02);
    EXPECT_NEAR(seconds_between(got[2], got[3]), 0.3, kPeriodSeconds + 0.01);
}

TEST_F(MidiOverJack, FinishLeavesNoNoteOn) {
    MidiOptions o;
    o.default_cue.length_s = 30;
    auto sink = virtual_sink(o);
    const auto patterns = named({"wave", "clap"});
    sink->trigger(trigger_of(0, 1), patterns[0], 0);
    sink->trigger(trigger_of(1, 1), patterns[1], 0);  // the same default note: the first ends
    std::this_thread::sleep_for(100ms);
    sink->finish({});
    const auto got = wait_for(4);
    ASSERT_EQ(got.size(), 4u);
    EXPECT_EQ(got[3].bytes, (std::array<std::uint8_t, 3>{0x80, 60, 0}));
    EXPECT_LT(seconds_between(got[0], got[3]), 0.1 + kPeriodSeconds + 0.05);  // not 30 s later
    // Dropped without finish: the destructor ends them too.
    sink->trigger(trigger_of(0, 2), patterns[0], 0);
    std::this_thread::sleep_for(50ms);
    sink.reset();
    const auto after = wait_for(6);
    ASSERT_EQ(after.size(), 6u);
    EXPECT_EQ(after[5].bytes, (std::array<std::uint8_t, 3>{0x80, 60, 0}));
}

TEST_F(MidiOverJack, AControlChangeFollowsAPatternsProgressAndRestsAtTheEnd) {
    MidiOptions o;
    o.per_pattern["wave"] = {2, 60, 100, 0.2, 21};
    auto sink = virtual_sink(o);
    const auto patterns = named({"clap", "wave"});  // clap: no CC
    std::vector<stream::PatternProgress> progress(2);
    auto tick = [&](float clap, float wave) {
        progress[0].progress = clap, progress[1].progress = wave;
        sink->continuous({0, 0, progress, {}}, patterns);
    };
    tick(0.9f, 0.0f);
    tick(0.9f, 0.5f);
    tick(0.9f, 0.5f);  // unchanged: not sent again
    tick(0.1f, 1.0f);
    sink->finish({});
    const auto got = wait_for(4);
    ASSERT_EQ(got.size(), 4u);
    EXPECT_EQ(got[0].bytes, (std::array<std::uint8_t, 3>{0xb1, 21, 0}));
    EXPECT_EQ(got[1].bytes, (std::array<std::uint8_t, 3>{0xb1, 21, 64}));  // 0.5 * 127 = 63.5
    EXPECT_EQ(got[2].bytes, (std::array<std::uint8_t, 3>{0xb1, 21, 127}));
    EXPECT_EQ(got[3].bytes, (std::array<std::uint8_t, 3>{0xb1, 21, 0}));  // at rest at the end
}

// Several performers: the CC follows performer 0's progress only; every performer's
// trigger sends the note. A rest (a show disarmed) sets the CC moved back to 0.
TEST_F(MidiOverJack, ACcFollowsTheFirstPerformerOnly) {
    MidiOptions o;
    o.per_pattern["wave"] = {2, 60, 100, 0.2, 21};
    auto sink = virtual_sink(o);
    const auto patterns = named({"wave"});
    std::vector<stream::PatternProgress> progress(1);
    auto tick = [&](float wave, std::int32_t performer) {
        progress[0].progress = wave;
        sink->continuous({0, 0, progress, performer == 0 ? "A" : "B", performer}, patterns);
    };
    tick(0.5f, 0);
    tick(1.0f, 1);  // performer 1's: not sent
    tick(0.5f, 1);
    sink->rest();
    tick(0.0f, 1);
    sink->trigger({0, 5, 0, 0, 0.0f, "B", 1}, patterns[0], 0);
    const auto got = wait_for(4);
    ASSERT_EQ(got.size(), 4u);
    EXPECT_EQ(got[0].bytes, (std::array<std::uint8_t, 3>{0xb1, 21, 64}));
    EXPECT_EQ(got[1].bytes, (std::array<std::uint8_t, 3>{0xb1, 21, 0})) << "the rest";
    EXPECT_EQ(got[2].bytes, (std::array<std::uint8_t, 3>{0x91, 60, 100})) << "performer 1's trigger sends the note";
}

// A show's cues changed while it runs (MidiSink::set_cues): the port stays open, so the
// receiver connected once hears the new cue; with only_cued a pattern without a cue is
// silent; a CC moved goes back to 0 first; a bad cue is refused and the old ones kept.
TEST_F(MidiOverJack, NewCuesKeepThePortAndItsConnections) {
    MidiOptions o;
    o.per_pattern["wave"] = {1, 60, 100, 0.05, 7};
    auto sink = virtual_sink(o);
    const auto patterns = named({"wave", "clap"});
    std::vector<stream::PatternProgress> progress(2);
    progress[0].progress = 1.0f;
    sink->continuous({0, 0, progress, {}}, patterns);  // wave's CC 7 at 127
    ASSERT_EQ(wait_for(1).size(), 1u);
    sink->set_cues({}, {{"clap", {4, 70, 80, 0.05, {}}}}, true);
    sink->trigger(trigger_of(0, 10), patterns[0], 0);  // wave: no cue now, silent
    sink->trigger(trigger_of(1, 11), patterns[1], 0);
    const auto got = wait_for(4);
    ASSERT_EQ(got.size(), 4u);
    EXPECT_EQ(got[1].bytes, (std::array<std::uint8_t, 3>{0xb0, 7, 0}));  // wave's CC at rest
    EXPECT_EQ(got[2].bytes, (std::array<std::uint8_t, 3>{0x93, 70, 80}));
    EXPECT_EQ(got[3].bytes, (std::array<std::uint8_t, 3>{0x83, 70, 0}));
    EXPECT_THROW(sink->set_cues({}, {{"clap", {17, 70, 80, 0.05, {}}}}, true), kinedex::Error);
    sink->trigger(trigger_of(1, 12), patterns[1], 0);
    const auto more = wait_for(6);
    ASSERT_EQ(more.size(), 6u);
    EXPECT_EQ(more[4].bytes, (std::array<std::uint8_t, 3>{0x93, 70, 80}));  // the cue kept
    EXPECT_EQ(sink->port(), "kinedex");
}

TEST_F(MidiOverJack, OnceRunningNeitherTheSinkNorItsThreadAllocates) {
    MidiOptions o;
    o.default_cue.length_s = 0.01;
    o.per_pattern["wave"] = {1, 70, 100, 0.01, 5};
    auto sink = virtual_sink(o);
    const auto patterns = named({"clap", "wave"});
    std::vector<stream::PatternProgress> progress(2);
    auto round = [&](int i) {
        sink->trigger(trigger_of(i % 2, i), patterns[i % 2], 0);
        progress[1].progress = static_cast<float>(i % 10) / 10.0f;
        sink->continuous({i, i / 120.0, progress, {}}, patterns);
    };
    round(0);  // the CC table is made at the first tick
    for (int i = 0; i < 300 && receiver_->count() < 3; ++i) std::this_thread::sleep_for(10ms);
    const std::uint64_t before = allocations();
    for (int i = 1; i <= 50; ++i) {
        round(i);
        std::this_thread::sleep_for(2ms);
    }
    sink->finish({});
    for (int i = 0; i < 300 && receiver_->count() < 3 + 50 * 3; ++i) std::this_thread::sleep_for(10ms);
    const std::uint64_t after = allocations();
    EXPECT_GE(receiver_->count(), 3u + 50 * 3);  // each round: a note on, its note off, a CC
    EXPECT_EQ(after - before, 0u);
}

TEST_F(MidiOverJack, ANamedPortIsConnectedToAndAMissingOneListsThePorts) {
    MidiOptions o;
    o.virtual_port = false;
    o.port = "receiver:in";
    {
        MidiSink sink(o);
        EXPECT_EQ(sink.port(), "receiver:in");
        std::this_thread::sleep_for(50ms);
        sink.trigger(trigger_of(0, 1), named({"wave"})[0], 0);
        sink.finish({});
    }
    const auto got = wait_for(2);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].bytes, (std::array<std::uint8_t, 3>{0x90, 60, 100}));
    o.port = "recei";  // part of the one port's name
    EXPECT_EQ(MidiSink(o).port(), "receiver:in");
    o.port = "synth";
    EXPECT_NE(what_of([&] { MidiSink{o}; }).find("MIDI over jack: no port named 'synth' (the ports: 'receiver:in')"),
              std::string::npos);
}

}  // namespace
}  // namespace kinedex::test
