// JSON lines on a stdio stream, per the contract: one object per trigger, a summary last;
// with continuous outputs, a line per tick:
//   {"continuous": {"frame": F, "t": T, "patterns": {"NAME": {"progress": P, "distance": D, "on": B}, ...}}}
#pragma once
#include <cstdio>

#include "kinedex/stream/pipeline.hpp"

namespace kinedex::stream {

class JsonLinesSink final : public Sink {
public:
    // continuous: print the continuous outputs' ticks (else they are ignored).
    explicit JsonLinesSink(std::FILE* out, bool continuous = false) : out_(out), continuous_(continuous) {}
    void trigger(const Trigger& t, const Pattern& p, double latency_us) override;
    void continuous(const Continuous& c, std::span<const Pattern> patterns) override;
    void finish(const Summary& s) override;

private:
    std::FILE* out_;
    bool continuous_;
};

// Human-readable lines for a terminal.
class TextSink final : public Sink {
public:
    explicit TextSink(std::FILE* out) : out_(out) {}
    void trigger(const Trigger& t, const Pattern& p, double latency_us) override;
    void finish(const Summary& s) override;

private:
    std::FILE* out_;
};

}  // namespace kinedex::stream
