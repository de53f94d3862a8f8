// Live input: decoding a VMC frame (kinedex's OSC reader next to liblo's), an Xsens MVN
// pose, a Rokoko Studio JSON datagram (simdjson's index and the numbers alone beside it), and
// a VMC performer at 120 Hz over loopback into the pipeline (packet arrival to trigger).
#include <benchmark/benchmark.h>
#include <lo/lo.h>
#include <simdjson.h>
#include <sys/resource.h>
#include <unistd.h>

#include <charconv>
#include <cstring>
#include <thread>

#include "kinedex/core/offline/pattern_learning.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/drivers/detail/json_number.hpp"
#include "kinedex/drivers/natnet_decoder.hpp"
#include "kinedex/drivers/rokoko_decoder.hpp"
#include "kinedex/drivers/vmc_decoder.hpp"
#include "kinedex/drivers/vmc_source.hpp"
#include "kinedex/drivers/xsens_decoder.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/sim/natnet_performer.hpp"
#include "kinedex/sim/rokoko_performer.hpp"
#include "kinedex/sim/vmc_performer.hpp"
#include "kinedex/sim/xsens_performer.hpp"
#include "kinedex/stream/pipeline.hpp"

namespace kinedex {
namespace {

const sim::Session& session(double seconds) {
    static const sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), seconds, 7));
    return s;
}

std::vector<std::vector<std::uint8_t>> bundles() {
    const Motion& m = session(30).motion;
    const RigMap rig = map_rig(m.skeleton, m.path);
    const sim::VmcPerformer performer(m, rig, false);
    std::vector<std::vector<std::uint8_t>> out;
    for (int i = 0; i < 256; ++i) out.push_back(sim::vmc_frame_bundle(performer.frame(i), i / 120.0));
    return out;
}

struct Count final : drivers::VmcDecoder::Listener {
    std::int64_t frames = 0;
    void frame(const drivers::VmcFrame&) override { ++frames; }
};

// One iteration: one frame's bundle (26 messages, the frame in one bundle) read and assembled.
void BM_VmcDecodeFrame(benchmark::State& state) {
    const auto packets = bundles();
    Count count;
    drivers::VmcDecoder decoder(count);
    std::size_t i = 0;
    for (auto _ : state) {
        decoder.feed(packets[i++ % packets.size()]);
        benchmark::DoNotOptimize(count.frames);
    }
    state.counters["bytes"] = static_cast<double>(packets[0].size());
}

// The same bundles dispatched by liblo 0.31 (its server on a Unix socket, never read:
// only lo_server_dispatch_data runs), to a handler that reads the same arguments.
int liblo_bone(const char*, const char* types, lo_arg** argv, int argc, lo_message, void* user) {
    float sum = 0;
    for (int a = 1; a < argc; ++a)
        if (types[a] == 'f') sum += argv[a]->f;
    *static_cast<float*>(user) += sum + static_cast<float>(argv[0]->s);
    return 0;
}
void BM_VmcDecodeFrameLiblo(benchmark::State& state) {
    const auto packets = bundles();
    const std::string path = "/tmp/kinedex_bench_osc_" + std::to_string(::getpid());
    lo_server server = lo_server_new_with_proto(path.c_str(), LO_UNIX, nullptr);
    float sink = 0;
    lo_server_add_method(server, nullptr, nullptr, liblo_bone, &sink);
    std::size_t i = 0;
    for (auto _ : state) {
        auto p = packets[i++ % packets.size()];
        lo_server_dispatch_data(server, p.data(), p.size());
        benchmark::DoNotOptimize(sink);
    }
    lo_server_free(server);
    ::unlink(path.c_str());
}

struct CountPoses final : drivers::XsensDecoder::Listener {
    std::int64_t poses = 0;
    void pose(const drivers::MvnPose&) override { ++poses; }
};

// One iteration: one body's pose (MXTP02, 23 segments) read, checked and assembled; Arg:
// segments a datagram (23: one datagram of 760 bytes, MVN's usual; 9: three datagrams).
void BM_XsensDecodeFrame(benchmark::State& state) {
    const Motion& m = session(30).motion;
    const RigMap rig = map_rig(m.skeleton, m.path);
    const sim::XsensPerformer performer(sim::VmcPerformer(m, rig, false));
    std::vector<std::vector<std::vector<std::uint8_t>>> poses;
    for (int i = 0; i < 256; ++i)
        poses.push_back(sim::mvn_pose_datagrams(performer.frame(i), static_cast<std::uint32_t>(i),
                                                static_cast<std::uint32_t>(i * 1000 / 120), 0,
                                                static_cast<int>(state.range(0))));
    CountPoses count;
    drivers::XsensDecoder decoder(count);
    std::uint32_t sample = 0;
    for (auto _ : state) {
        // The sample counter moves on each pose (a repeated one would be skipped unread).
        auto& pose = poses[sample % poses.size()];
        for (auto& d : pose) {
            d[6] = static_cast<std::uint8_t>(sample >> 24), d[7] = static_cast<std::uint8_t>(sample >> 16);
            d[8] = static_cast<std::uint8_t>(sample >> 8), d[9] = static_cast<std::uint8_t>(sample);
            decoder.feed(d);
        }
        ++sample;
        benchmark::DoNotOptimize(count.poses);
    }
    if (count.poses != static_cast<std::int64_t>(state.iterations())) state.SkipWithError("a pose was not decoded");
    state.counters["datagrams"] = static_cast<double>(poses[0].size());
}

struct CountRokoko final : drivers::RokokoDecoder::Listener {
    std::int64_t poses = 0;
    void pose(const drivers::RokokoPose&) override { ++poses; }
};

// Rokoko Studio's JSON v3 datagrams of a sim performer: Arg actors in each (the last one
// followed), 23 body joints an actor.
std::vector<std::vector<std::uint8_t>> rokoko_datagrams(int actors) {
    const Motion& m = session(30).motion;
    const RigMap rig = map_rig(m.skeleton, m.path);
    static const sim::RokokoPerformer performer(sim::VmcPerformer(m, rig, false));
    std::vector<std::vector<std::uint8_t>> out;
    for (int i = 0; i < 256; ++i) {
        std::vector<sim::RokokoActor> list;
        for (int a = 0; a < actors; ++a)
            list.push_back({a + 1 == actors ? "Performer" : "Other" + std::to_string(a), &performer.frame(i), 1});
        out.push_back(sim::rokoko_datagram(list, i / 120.0, 120));
    }
    return out;
}

// One iteration: one of the datagrams read, its followed actor's joints checked and kept;
// by the decoder as made (its fast reader first), or by its general reader alone
// (simdjson's On-Demand API; `general`).
void decode_rokoko_datagrams(benchmark::State& state, const std::vector<std::vector<std::uint8_t>>& datagrams,
                             bool general = false) {
    CountRokoko count;
    drivers::RokokoDecoder decoder(count, "Performer");
    decoder.read_generally_only(general);
    std::size_t i = 0;
    for (auto _ : state) {
        decoder.feed(datagrams[i++ % datagrams.size()]);
        benchmark::DoNotOptimize(count.poses);
    }
    if (count.poses != static_cast<std::int64_t>(state.iterations())) state.SkipWithError("a pose was not decoded");
    state.counters["bytes"] = static_cast<double>(datagrams[0].size());
}

void BM_RokokoDecodeFrame(benchmark::State& state) {
    decode_rokoko_datagrams(state, rokoko_datagrams(static_cast<int>(state.range(0))));
}

// The same datagrams by the general reader alone (the decoder before the fast reader).
void BM_RokokoDecodeFrameGeneral(benchmark::State& state) {
    decode_rokoko_datagrams(state, rokoko_datagrams(static_cast<int>(state.range(0))), true);
}

// The number tokens of a datagram (where each begins and ends): every byte that starts a
// number outside a string (the sim sender writes no blanks).
std::vector<std::pair<std::size_t, std::size_t>> number_tokens(const std::vector<std::uint8_t>& d) {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    bool in_string = false;
    for (std::size_t i = 0; i < d.size(); ++i) {
        const char c = static_cast<char>(d[i]);
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
            continue;
        }
        if (c == '"') {
            in_string = true;
        } else if (c == '-' || (c >= '0' && c <= '9')) {
            std::size_t e = i;
            while (e < d.size() && std::strchr("0123456789+-.eE", static_cast<char>(d[e])) != nullptr) ++e;
            out.push_back({i, e});
            i = e - 1;
        }
    }
    return out;
}

// The same datagrams with every number written as the float it is, in its shortest form
// (at most 9 digits, as a sender serialising floats writes them), not the double the sim
// sender's JSON library writes (up to 17).
std::vector<std::vector<std::uint8_t>> rokoko_float_digit_datagrams(int actors) {
    std::vector<std::vector<std::uint8_t>> out;
    for (const auto& d : rokoko_datagrams(actors)) {
        std::vector<std::uint8_t> shorter;
        std::size_t at = 0;
        for (const auto& [b, e] : number_tokens(d)) {
            shorter.insert(shorter.end(), d.begin() + static_cast<std::ptrdiff_t>(at),
                           d.begin() + static_cast<std::ptrdiff_t>(b));
            double v = 0;
            std::from_chars(reinterpret_cast<const char*>(d.data() + b), reinterpret_cast<const char*>(d.data() + e),
                            v);
            char text[32];
            const auto written = std::to_chars(text, text + sizeof text, static_cast<float>(v));
            shorter.insert(shorter.end(), text, written.ptr);
            at = e;
        }
        shorter.insert(shorter.end(), d.begin() + static_cast<std::ptrdiff_t>(at), d.end());
        out.push_back(std::move(shorter));
    }
    return out;
}

void BM_RokokoDecodeFrameFloatDigits(benchmark::State& state) {
    decode_rokoko_datagrams(state, rokoko_float_digit_datagrams(static_cast<int>(state.range(0))));
}

// One actor's datagrams and each one's number tokens. digits 1: the sim sender's digits;
// 9: the float digits.
struct RokokoNumbers {
    std::vector<std::vector<std::uint8_t>> datagrams;
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> tokens;
};
RokokoNumbers rokoko_numbers(std::int64_t digits) {
    RokokoNumbers out{digits == 9 ? rokoko_float_digit_datagrams(1) : rokoko_datagrams(1), {}};
    for (const auto& d : out.datagrams) out.tokens.push_back(number_tokens(d));
    return out;
}

// Every number token of one actor's datagrams converted by `read(begin, end, datagram_end)`
// (its value), each token's place known beforehand. digits: as rokoko_numbers.
template <class Read>
void convert_rokoko_numbers(benchmark::State& state, Read&& read) {
    const auto [datagrams, tokens] = rokoko_numbers(state.range(0));
    std::size_t i = 0;
    double sum = 0;
    for (auto _ : state) {
        const std::size_t k = i++ % datagrams.size();
        const char* text = reinterpret_cast<const char*>(datagrams[k].data());
        const char* end = text + datagrams[k].size();
        for (const auto& [b, e] : tokens[k]) sum += read(text + b, text + e, end);
        benchmark::DoNotOptimize(sum);
    }
    state.counters["numbers"] = static_cast<double>(tokens[0].size());
}

// Only the numbers converted (std::from_chars, correctly rounded): what any reader of this
// JSON spends at least. Arg 1: the sim sender's digits; 9: the float digits.
void BM_RokokoNumbersOnly(benchmark::State& state) {
    convert_rokoko_numbers(state, [](const char* b, const char* e, const char*) {
        double v = 0;
        std::from_chars(b, e, v);
        return v;
    });
}

// The same numbers by the decoder's own number reader (drivers/detail/json_number.hpp: scanned,
// then the float shown equal to the correctly rounded double's, without that double).
void BM_RokokoNumbersOnlyOwnReader(benchmark::State& state) {
    convert_rokoko_numbers(state, [&](const char* b, const char* e, const char* end) {
        drivers::JsonDecimal n;
        float f = 0;
        double approx = 0;
        if (drivers::scan_json_number(b, end, n) != e || !drivers::json_decimal_to_float(n, f, approx))
            state.SkipWithError("a number the fast path did not take");
        return static_cast<double>(f);
    });
}

// simdjson's first stage alone over the same datagrams (its index of the structure, no
// value read): the share of the decode that is the library's own.
void BM_RokokoSimdjsonIndexOnly(benchmark::State& state) {
    const auto datagrams = rokoko_datagrams(static_cast<int>(state.range(0)));
    simdjson::ondemand::parser parser(drivers::RokokoLimits::kMaxDatagramBytes);
    std::vector<char> padded(drivers::RokokoLimits::kMaxDatagramBytes + simdjson::SIMDJSON_PADDING, ' ');
    std::size_t i = 0;
    for (auto _ : state) {
        const auto& d = datagrams[i++ % datagrams.size()];
        std::memcpy(padded.data(), d.data(), d.size());
        simdjson::ondemand::document doc;
        benchmark::DoNotOptimize(parser.iterate(padded.data(), d.size(), padded.size()).get(doc));
    }
}

struct CountFrames final : drivers::NatNetFrameDecoder::Listener {
    std::int64_t frames = 0;
    void frame(const drivers::NatNetFrame&) override { ++frames; }
};

// One iteration: one body's NatNet frame (Motive's 21-bone skeleton beside a marker set, a
// rigid body and a labeled marker, as Motive streams them) read through every section and
// checked; Arg: the NatNet version, 31 (3.1, walked item by item) or 41 (4.1, byte counts).
void BM_NatNetDecodeFrame(benchmark::State& state) {
    const Motion& m = session(30).motion;
    const RigMap rig = map_rig(m.skeleton, m.path);
    const sim::NatNetPerformer performer(sim::VmcPerformer(m, rig, false), true);
    sim::NatNetStreamLayout layout;
    layout.major = static_cast<int>(state.range(0)) / 10;
    layout.minor = static_cast<int>(state.range(0)) % 10;
    std::vector<std::vector<std::uint8_t>> frames;
    for (int i = 0; i < 256; ++i) frames.push_back(sim::natnet_frame_packet(performer.frame(i), i, i / 120.0, layout));
    drivers::NatNetModel model;
    if (drivers::parse_natnet_model(sim::natnet_model_packet(performer, layout), {layout.major, layout.minor}, model)
            .failed())
        state.SkipWithError("the model did not parse");
    CountFrames count;
    drivers::NatNetFrameDecoder decoder(count, {layout.major, layout.minor}, model.skeletons.at(0));
    std::uint32_t number = 0;
    for (auto _ : state) {
        // The frame number moves on each frame (an older one would be counted late).
        auto& f = frames[number % frames.size()];
        for (int k = 0; k < 4; ++k) f[4 + k] = static_cast<std::uint8_t>(number >> (8 * k));
        decoder.feed(f);
        ++number;
        benchmark::DoNotOptimize(count.frames);
    }
    if (count.frames != static_cast<std::int64_t>(state.iterations())) state.SkipWithError("a frame was not decoded");
    state.counters["bytes"] = static_cast<double>(frames[0].size());
}

class NullSink final : public stream::Sink {
public:
    void trigger(const stream::Trigger&, const Pattern&, double) override {}
};

// A sim performer sent at 120 Hz (real time) over loopback into a VMC source and the
// pipeline with patterns that fire on it: packet arrival to processed frame, and to the
// trigger handed to the sinks, and the process's CPU time over the session's (cpu_share: 1
// is one core kept busy). One iteration is the whole session (30 s). Arg 0: the pipeline's
// threads poll (`--low-latency`); 1: they sleep on a futex until woken (the default).
double cpu_seconds() {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

void BM_VmcLoopbackLatency(benchmark::State& state) {
    const sim::Session& s = session(30);
    const RigMap rig = map_rig(s.motion.skeleton, s.motion.path);
    const sim::VmcPerformer performer(s.motion, rig, false);
    // Every labelled action of the session as a pattern (so that triggers come often).
    std::vector<Pattern> patterns;
    {
        const Poses poses = compute_poses(s.motion, rig);
        const auto codes = compute_features(poses, rest_body_units(s.motion.skeleton, rig));
        std::vector<PatternCode> all;
        for (const auto& c : codes) all.push_back(combined_code(c));
        for (std::size_t l = 0; l < s.labels.size(); ++l) {
            const auto& label = s.labels[l];
            std::vector<std::vector<PatternCode>> ex = {
                decimate(std::span(all).subspan(static_cast<std::size_t>(label.start),
                                                static_cast<std::size_t>(label.end - label.start)),
                         4)};
            patterns.push_back(
                learn_pattern(std::string(sim::action_name(label.action)) + std::to_string(l), ex, {}, {}));
        }
    }
    NullSink sink;
    stream::Summary sum;
    for (auto _ : state) {
        drivers::VmcOptions o;
        o.port = 0;
        o.fps = 120;
        drivers::VmcSource source(o);
        sim::SendOptions send;
        std::jthread sender(
            [&](std::stop_token stop) { sim::send_vmc(performer, "127.0.0.1", source.port(), send, stop); });
        source.wait_for_sender({});
        stream::PipelineOptions options;
        options.poll = options.sink_poll = state.range(0) == 0;
        stream::Pipeline pipeline(patterns, {&sink}, options);
        std::stop_source stop;
        std::jthread stopper([&] {
            sender.join();
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
            stop.request_stop();
        });
        const double cpu0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        sum = pipeline.run(source, stop.get_token());
        state.counters["cpu_share"] =
            (cpu_seconds() - cpu0) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    state.counters["frames"] = static_cast<double>(sum.frames);
    state.counters["triggers"] = static_cast<double>(sum.triggers);
    state.counters["frame_p50_us"] = sum.latency_p50_us;
    state.counters["frame_p99_us"] = sum.latency_p99_us;
    state.counters["trigger_p50_us"] = sum.trigger_latency_p50_us;
    state.counters["trigger_p99_us"] = sum.trigger_latency_p99_us;
    state.counters["trigger_max_us"] = sum.trigger_latency_max_us;
}

BENCHMARK(BM_VmcDecodeFrame);
BENCHMARK(BM_VmcDecodeFrameLiblo);
BENCHMARK(BM_XsensDecodeFrame)->Arg(23)->Arg(9);
BENCHMARK(BM_RokokoDecodeFrame)->Arg(1)->Arg(5);
BENCHMARK(BM_RokokoDecodeFrameGeneral)->Arg(1)->Arg(5);
BENCHMARK(BM_RokokoSimdjsonIndexOnly)->Arg(1);
BENCHMARK(BM_RokokoDecodeFrameFloatDigits)->Arg(1);
BENCHMARK(BM_RokokoNumbersOnly)->Arg(1)->Arg(9);
BENCHMARK(BM_RokokoNumbersOnlyOwnReader)->Arg(1)->Arg(9);
BENCHMARK(BM_NatNetDecodeFrame)->Arg(31)->Arg(41);
BENCHMARK(BM_VmcLoopbackLatency)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kinedex
