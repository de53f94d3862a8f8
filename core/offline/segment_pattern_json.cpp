#include "kinedex/core/offline/segment_pattern_json.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/json_fields.hpp"
#include "kinedex/core/offline/pattern_json.hpp"

namespace kinedex {

namespace {

// The bits of the mask, in set order: element strings have one character per listed feature.
std::vector<int> mask_bits(FeatureSet set, FeatureCode mask) {
    std::vector<int> bits;
    for (int b = 0; b < kSetSize[static_cast<int>(set)]; ++b)
        if (mask >> b & 1) bits.push_back(b);
    return bits;
}

}  // namespace

void write_segment_fields(const SegmentPattern& p, nlohmann::json& j) {
    j["kind"] = "segments";
    j["set"] = kSetNames[static_cast<int>(p.set)];
    j["mode"] = query_mode_name(p.mode);
    const std::vector<int> bits = mask_bits(p.set, p.mask);
    std::vector<std::string> names, elements;
    for (int b : bits) names.emplace_back(feature_name(p.set, b));
    // A fuzzy element lists its vectors separated by '|', its first vector first.
    for (std::size_t k = 0; k < p.values.size(); ++k) {
        std::string e;
        for (FeatureCode v : element_vectors(p, k)) {
            if (!e.empty()) e += '|';
            for (int b : bits) e += (v >> b & 1) ? '1' : '0';
        }
        elements.push_back(e);
    }
    j["features"] = names;
    j["elements"] = elements;
    j["lead_s"] = p.lead_s;
    j["tail_s"] = p.tail_s;
    j["duration_s"] = {p.min_s, p.max_s};
    j["refractory_s"] = p.refractory_s;
}

SegmentPattern read_segment_fields(const std::string& path, const nlohmann::json& j) {
    const JsonFields f(path, j);
    SegmentPattern p;
    const std::string set = f.text("set");
    const auto s = parse_feature_set(set);
    if (!s) f.fail("set", "must be lower, upper or mixed, got '" + set + "'");
    p.set = *s;
    const std::string mode = f.text_or("mode", "adaptive");
    const auto m = parse_query_mode(mode);
    if (!m) f.fail("mode", "must be exact, fuzzy or adaptive, got '" + mode + "'");
    p.mode = *m;
    std::vector<int> bits;
    for (const std::string& n : f.texts_or("features")) {
        const auto feature = find_feature(n);
        if (!feature || feature->set != p.set)
            fail_in_file(path, "feature '" + n + "' is not one of the " + set + " set");
        if (p.mask >> feature->bit & 1) fail_in_file(path, "feature '" + n + "' listed twice");
        p.mask |= static_cast<FeatureCode>(1u << feature->bit);
        bits.push_back(feature->bit);
    }
    if (!f.has("features")) f.fail("features", "is missing");
    if (!f.has("elements")) f.fail("elements", "is missing");
    std::size_t k = 0;
    for (const std::string& e : f.texts_or("elements")) {
        std::vector<FeatureCode> vectors;
        for (std::size_t from = 0; from <= e.size();) {
            const std::size_t bar = std::min(e.find('|', from), e.size());
            const std::string one = e.substr(from, bar - from);
            if (one.size() != bits.size() || one.find_first_not_of("01") != std::string::npos)
                fail_in_file(path, "element " + std::to_string(k) + " ('" + e +
                                       "') must have a 0 or 1 for each of the " + std::to_string(bits.size()) +
                                       " listed features (several vectors separated by '|')");
            FeatureCode v = 0;
            for (std::size_t i = 0; i < bits.size(); ++i)
                if (one[i] == '1') v |= static_cast<FeatureCode>(1u << bits[i]);
            vectors.push_back(v);
            from = bar + 1;
        }
        p.values.push_back(vectors.front());
        p.alternatives.emplace_back(vectors.begin() + 1, vectors.end());
        std::sort(p.alternatives.back().begin(), p.alternatives.back().end());
        ++k;
    }
    if (!has_alternatives(p)) p.alternatives.clear();
    p.lead_s = f.number_or("lead_s", 0.0, 0, kMaxPatternSeconds);
    p.tail_s = f.number_or("tail_s", 0.0, 0, kMaxPatternSeconds);
    if (f.has("duration_s")) {
        const std::vector<double> d = f.numbers("duration_s", 0, kMaxPatternSeconds);
        if (d.size() != 2) f.fail("duration_s", "must be [shortest, longest] in seconds");
        p.min_s = d[0], p.max_s = d[1];
    }
    p.refractory_s = f.number_or("refractory_s", 0.0, 0, kMaxPatternSeconds);
    try {
        check_segment_pattern(p);
    } catch (const Error& e) {
        fail_in_file(path, e.what());
    }
    return p;
}

}  // namespace kinedex
