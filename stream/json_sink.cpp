#include "kinedex/stream/json_sink.hpp"

#include <nlohmann/json.hpp>

#include "kinedex/stream/summary_figures.hpp"

namespace kinedex::stream {

void JsonLinesSink::trigger(const Trigger& t, const Pattern& p, double latency_us) {
    // The name goes through the JSON library for escaping; this runs on the sink thread.
    const std::string name = nlohmann::json(p.name).dump();
    // Several performers: whose trigger (a field of its own, absent with one performer).
    const std::string performer =
        t.performer.empty() ? std::string() : ", \"performer\": " + nlohmann::json(std::string(t.performer)).dump();
    std::fprintf(out_, "{\"trigger\": %s%s, \"frame\": %lld, \"t\": %.6f, \"latency_us\": %.2f}\n", name.c_str(),
                 performer.c_str(), static_cast<long long>(t.frame), t.t, latency_us);
    std::fflush(out_);
}

void JsonLinesSink::continuous(const Continuous& c, std::span<const Pattern> patterns) {
    if (!continuous_) return;
    nlohmann::json values = nlohmann::json::object();
    for (std::size_t i = 0; i < patterns.size(); ++i) {
        const PatternProgress& v = c.patterns[i];
        values[patterns[i].name] = {{"progress", v.progress}, {"distance", v.distance}, {"on", v.on}};
    }
    nlohmann::json line = {{"continuous", {{"frame", c.frame}, {"t", c.t}, {"patterns", std::move(values)}}}};
    if (!c.performer.empty()) line["continuous"]["performer"] = std::string(c.performer);
    std::fprintf(out_, "%s\n", line.dump().c_str());
    std::fflush(out_);
}

void JsonLinesSink::finish(const Summary& s) {
    nlohmann::json j;
    nlohmann::json& summary = j["summary"];
    for (const SummaryCount& c : kSummaryCounts) summary[c.name] = s.*c.value;
    for (const SummaryValue& v : kSummaryValues) summary[v.name] = s.*v.value;
    for (const SummaryLatency& l : kSummaryLatencies) {
        nlohmann::json& quantiles = summary[std::string(l.measure) + "_us"];
        for (std::size_t q = 0; q < kLatencyQuantiles.size(); ++q) quantiles[kLatencyQuantiles[q]] = s.*l.quantiles[q];
    }
    for (const auto& [k, v] : s.source_counters) j["summary"]["source"][k] = v;
    if (s.source_fault.count > 0)
        j["summary"]["source_fault"] = {{"reason", s.source_fault.reason},
                                        {"where", s.source_fault.where},
                                        {"count", s.source_fault.count},
                                        {"of", s.source_fault.of}};
    std::fprintf(out_, "%s\n", j.dump().c_str());
    std::fflush(out_);
}

void TextSink::trigger(const Trigger& t, const Pattern& p, double latency_us) {
    char match[32] = "segments";  // a segment pattern matches its segments exactly: no distance
    if (p.motion_template()) std::snprintf(match, sizeof match, "distance %.3f", t.score);
    if (!t.performer.empty())  // several performers: whose, first
        std::fprintf(out_, "  %9.3f s  frame %7lld  %.*s: %-16s (%s, %.0f us after the frame arrived)\n", t.t,
                     static_cast<long long>(t.frame), static_cast<int>(t.performer.size()), t.performer.data(),
                     p.name.c_str(), match, latency_us);
    else
        std::fprintf(out_, "  %9.3f s  frame %7lld  %-16s (%s, %.0f us after the frame arrived)\n", t.t,
                     static_cast<long long>(t.frame), p.name.c_str(), match, latency_us);
    std::fflush(out_);
}

void TextSink::finish(const Summary& s) {
    std::fprintf(out_,
                 "  %lld frames, %lld triggers, %.0f frames/s, %lld dropped\n"
                 "  latency, frame arrival to processed: p50 %.1f us, p99 %.1f us, max %.1f us\n"
                 "  latency, frame arrival to trigger out: p50 %.1f us, p99 %.1f us, max %.1f us\n",
                 static_cast<long long>(s.frames), static_cast<long long>(s.triggers), s.frames_per_s,
                 static_cast<long long>(s.dropped), s.latency_p50_us, s.latency_p99_us, s.latency_max_us,
                 s.trigger_latency_p50_us, s.trigger_latency_p99_us, s.trigger_latency_max_us);
    for (const auto& [k, v] : s.source_counters)
        std::fprintf(out_, "  source %s: %lld\n", k.c_str(), static_cast<long long>(v));
    if (s.source_fault.count > 0)
        std::fprintf(out_, "  source refused most often: %s (%s), %lld of %lld\n", s.source_fault.reason.c_str(),
                     s.source_fault.where.c_str(), static_cast<long long>(s.source_fault.count),
                     static_cast<long long>(s.source_fault.of));
}

}  // namespace kinedex::stream
