// docs/embedding.md's example: replays a motion file through the live pipeline with the
// given patterns, printing each trigger as a light cue would take it.
//   embed MOTION.bvh|MOTION.amc PATTERN.json...
#include <cstdio>
#include <kinedex/core/offline/error.hpp>         // InputError
#include <kinedex/core/offline/motion_file.hpp>   // read_motion
#include <kinedex/core/offline/pattern_json.hpp>  // pattern_from_json
#include <kinedex/core/offline/text.hpp>          // read_file
#include <kinedex/drivers/file_replay.hpp>
#include <kinedex/stream/pipeline.hpp>
#include <stop_token>
#include <vector>

// A sink: called on the pipeline's sink thread for every trigger, never on the per-frame
// thread, so it may take its time (within the trigger queue's room).
struct LightCue final : kinedex::stream::Sink {
    int fired = 0;
    void trigger(const kinedex::stream::Trigger& t, const kinedex::Pattern& p, double latency_us) override {
        std::printf("%s at frame %lld (%.0f us)\n", p.name.c_str(), static_cast<long long>(t.frame), latency_us);
        ++fired;
    }
};

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s MOTION PATTERN.json...\n", argv[0]);
        return 2;
    }
    try {
        std::vector<kinedex::Pattern> patterns;
        for (int i = 2; i < argc; ++i)
            patterns.push_back(kinedex::pattern_from_json(argv[i], kinedex::read_file(argv[i])));
        LightCue cue;
        kinedex::stream::Pipeline pipeline(std::move(patterns), {&cue});
        // Speed 0: as fast as the machine goes (1.0 would pace the frames in real time).
        kinedex::drivers::FileReplaySource source(kinedex::read_motion(argv[1]), /*speed=*/0.0);
        std::stop_source stop;  // stop.request_stop() from another thread ends the run early
        const kinedex::stream::Summary summary = pipeline.run(source, stop.get_token());
        std::printf("%d triggers over %lld frames\n", cue.fired, static_cast<long long>(summary.frames));
        return 0;
    } catch (const kinedex::InputError& e) {
        std::fprintf(stderr, "embed: %s\n", e.what());
        return 1;
    }
}
