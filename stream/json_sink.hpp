// JSON lines on a stdio stream, per the contract: one object per trigger, a summary last.
#pragma once
#include <cstdio>

#include "kinedex/stream/pipeline.hpp"

namespace kinedex::stream {

class JsonLinesSink final : public Sink {
public:
    explicit JsonLinesSink(std::FILE* out) : out_(out) {}
    void trigger(const Trigger& t, const Pattern& p, double latency_us) override;
    void finish(const Summary& s) override;

private:
    std::FILE* out_;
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
