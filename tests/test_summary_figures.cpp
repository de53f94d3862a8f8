// The summary's figures as the front ends show them: the JSON sink's summary line against
// the command-line contract's names (docs/cli-contract.md) and the ones added since, each
// with the value it was given.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "kinedex/stream/json_sink.hpp"
#include "kinedex/stream/summary_figures.hpp"

namespace kinedex {
namespace {

// A summary whose every figure differs from every other.
stream::Summary distinct_summary() {
    stream::Summary s;
    s.frames = 1, s.triggers = 2, s.dropped = 3, s.segments = 4, s.swaps = 5, s.continuous_dropped = 6;
    s.seconds = 7.5, s.frames_per_s = 8.5;
    s.latency_p50_us = 9.5, s.latency_p99_us = 10.5, s.latency_max_us = 11.5;
    s.trigger_latency_p50_us = 12.5, s.trigger_latency_p99_us = 13.5, s.trigger_latency_max_us = 14.5;
    s.source_counters = {{"lost", 15}, {"kernel_dropped", 16}};
    return s;
}

nlohmann::json summary_line(const stream::Summary& s) {
    char* text = nullptr;
    std::size_t size = 0;
    std::FILE* out = open_memstream(&text, &size);
    if (out == nullptr) throw std::runtime_error("open_memstream failed");
    stream::JsonLinesSink(out).finish(s);
    std::fclose(out);
    const std::string line(text, size);
    std::free(text);
    return nlohmann::json::parse(line);
}

TEST(SummaryFigures, TheJsonLineHasTheContractsNamesAndTheOnesAdded) {
    const nlohmann::json j = summary_line(distinct_summary())["summary"];
    // The contract's: frames, triggers, frames_per_s, latency_us {p50, p99, max}, dropped.
    EXPECT_EQ(j["frames"], 1);
    EXPECT_EQ(j["triggers"], 2);
    EXPECT_EQ(j["frames_per_s"], 8.5);
    EXPECT_EQ(j["latency_us"], (nlohmann::json{{"p50", 9.5}, {"p99", 10.5}, {"max", 11.5}}));
    EXPECT_EQ(j["dropped"], 3);
    // Added since.
    EXPECT_EQ(j["segments"], 4);
    EXPECT_EQ(j["swaps"], 5);
    EXPECT_EQ(j["continuous_dropped"], 6);
    EXPECT_EQ(j["seconds"], 7.5);
    EXPECT_EQ(j["trigger_latency_us"], (nlohmann::json{{"p50", 12.5}, {"p99", 13.5}, {"max", 14.5}}));
    EXPECT_EQ(j["source"], (nlohmann::json{{"lost", 15}, {"kernel_dropped", 16}}));
    EXPECT_FALSE(j.contains("source_fault"));  // nothing refused
}

TEST(SummaryFigures, FlatNamesPutEachQuantileInItsName) {
    nlohmann::json flat;
    auto put = [&](const std::string& name, auto value) {
        EXPECT_FALSE(flat.contains(name)) << name << " twice";
        flat[name] = value;
    };
    stream::each_flat_summary_figure(distinct_summary(), put, put);
    EXPECT_EQ(flat.size(), 14u);
    EXPECT_EQ(flat["latency_p50_us"], 9.5);
    EXPECT_EQ(flat["latency_max_us"], 11.5);
    EXPECT_EQ(flat["trigger_latency_p99_us"], 13.5);
    EXPECT_EQ(flat["continuous_dropped"], 6);
    EXPECT_EQ(flat["seconds"], 7.5);
}

}  // namespace
}  // namespace kinedex
