// The names of a stream's summary figures, one table for every front end that shows them:
// the JSON sink's summary line, serve's summary event and Python's replay(). A figure added
// here is shown by all three under one name. Counts and values are shown flat
// ("frames": 123); each latency is three quantiles, nested in the JSON sink's line
// ("latency_us": {"p50": ...}, as the command-line contract has it) and flat elsewhere
// ("latency_p50_us").
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "kinedex/stream/sink.hpp"

namespace kinedex::stream {

struct SummaryCount {
    const char* name;
    std::int64_t Summary::*value;
};
inline constexpr std::array<SummaryCount, 6> kSummaryCounts{{
    {"frames", &Summary::frames},
    {"triggers", &Summary::triggers},
    {"dropped", &Summary::dropped},  // frames the per-frame thread had no room for
    {"segments", &Summary::segments},
    {"swaps", &Summary::swaps},
    {"continuous_dropped", &Summary::continuous_dropped},
}};

// Figures that are not counts: the stream's length and its rate.
struct SummaryValue {
    const char* name;
    double Summary::*value;
};
inline constexpr std::array<SummaryValue, 2> kSummaryValues{{
    {"seconds", &Summary::seconds},
    {"frames_per_s", &Summary::frames_per_s},
}};

// A latency's three quantiles, by name, in the order of SummaryLatency::quantiles.
inline constexpr std::array<const char*, 3> kLatencyQuantiles{"p50", "p99", "max"};
struct SummaryLatency {
    const char* measure;  // "latency": frame arrival to processed; "trigger_latency": to the sinks
    std::array<double Summary::*, 3> quantiles;  // microseconds, as kLatencyQuantiles names them
};
inline constexpr std::array<SummaryLatency, 2> kSummaryLatencies{{
    {"latency", {&Summary::latency_p50_us, &Summary::latency_p99_us, &Summary::latency_max_us}},
    {"trigger_latency",
     {&Summary::trigger_latency_p50_us, &Summary::trigger_latency_p99_us, &Summary::trigger_latency_max_us}},
}};

// Every figure by its flat name ("frames", "latency_p99_us", ...), in the tables' order:
// count(name, int64) for the counts, figure(name, double) for the values and latencies.
template <class OnCount, class OnFigure>
void each_flat_summary_figure(const Summary& s, OnCount&& count, OnFigure&& figure) {
    for (const SummaryCount& c : kSummaryCounts) count(std::string(c.name), s.*c.value);
    for (const SummaryValue& v : kSummaryValues) figure(std::string(v.name), s.*v.value);
    for (const SummaryLatency& l : kSummaryLatencies)
        for (std::size_t q = 0; q < kLatencyQuantiles.size(); ++q)
            figure(std::string(l.measure) + "_" + kLatencyQuantiles[q] + "_us", s.*l.quantiles[q]);
}

}  // namespace kinedex::stream
