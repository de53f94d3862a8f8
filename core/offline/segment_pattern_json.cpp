#include "core/offline/segment_pattern_json.hpp"

#include <nlohmann/json.hpp>

#include "core/offline/error.hpp"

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
    for (FeatureCode v : p.values) {
        std::string e;
        for (int b : bits) e += (v >> b & 1) ? '1' : '0';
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
    SegmentPattern p;
    const std::string set = j.at("set").get<std::string>();
    const auto s = parse_feature_set(set);
    if (!s) fail_in_file(path, "unknown set '" + set + "' (lower, upper or mixed)");
    p.set = *s;
    const std::string mode = j.value("mode", std::string("adaptive"));
    const auto m = parse_query_mode(mode);
    if (!m) fail_in_file(path, "unknown mode '" + mode + "' (exact, fuzzy or adaptive)");
    p.mode = *m;
    std::vector<int> bits;
    for (const auto& name : j.at("features")) {
        const std::string n = name.get<std::string>();
        const auto f = find_feature(n);
        if (!f || f->set != p.set) fail_in_file(path, "feature '" + n + "' is not one of the " + set + " set");
        if (p.mask >> f->bit & 1) fail_in_file(path, "feature '" + n + "' listed twice");
        p.mask |= static_cast<FeatureCode>(1u << f->bit);
        bits.push_back(f->bit);
    }
    std::size_t k = 0;
    for (const auto& element : j.at("elements")) {
        const std::string e = element.get<std::string>();
        if (e.size() != bits.size() || e.find_first_not_of("01") != std::string::npos)
            fail_in_file(path, "element " + std::to_string(k) + " ('" + e + "') must have a 0 or 1 for each of the " +
                                   std::to_string(bits.size()) + " listed features");
        FeatureCode v = 0;
        for (std::size_t i = 0; i < bits.size(); ++i)
            if (e[i] == '1') v |= static_cast<FeatureCode>(1u << bits[i]);
        p.values.push_back(v);
        ++k;
    }
    p.lead_s = j.value("lead_s", 0.0);
    p.tail_s = j.value("tail_s", 0.0);
    if (j.contains("duration_s")) {
        p.min_s = j.at("duration_s").at(0).get<double>();
        p.max_s = j.at("duration_s").at(1).get<double>();
    }
    p.refractory_s = j.value("refractory_s", 0.0);
    try {
        check_segment_pattern(p);
    } catch (const std::invalid_argument& e) {
        fail_in_file(path, e.what());
    }
    return p;
}

}  // namespace kinedex
