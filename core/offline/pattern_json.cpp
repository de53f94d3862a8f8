#include "core/offline/pattern_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/offline/error.hpp"
#include "core/offline/segment_pattern_json.hpp"

namespace kinedex {

std::string pattern_to_json(const Pattern& p) {
    nlohmann::json j;
    j["format"] = "kinedex-pattern";
    j["version"] = 1;
    j["name"] = p.name;
    if (const SegmentPattern* sp = p.segment_pattern()) {
        write_segment_fields(*sp, j);
        j["examples"] = p.examples;
        j["mirrored"] = p.mirrored;
        return j.dump(1) + "\n";
    }
    const MotionTemplate& t = *p.motion_template();
    j["kind"] = "motion_template";
    j["rate_hz"] = kTemplateRate;
    const int count = feature_count(t.features);
    j["feature_set"] = feature_set_name(t.features);
    std::vector<std::string> names;
    for (int f = 0; f < count; ++f) names.emplace_back(pattern_feature_name(t.features, f));
    j["features"] = names;
    j["template"] = nlohmann::json::array();
    for (const auto& c : t.mt) {
        std::vector<double> col;
        for (int f = 0; f < count; ++f) col.push_back(std::round(c[f] * 1000.0) / 1000.0);
        j["template"].push_back(col);
    }
    j["threshold"] = t.threshold;
    j["gray_delta"] = std::round(static_cast<double>(t.gray_delta) * 1e6) / 1e6;  // 0.05, not 0.0500000007
    j["duration_s"] = {t.min_seconds, t.max_seconds};
    j["example_distances"] = t.example_distances;
    j["examples"] = p.examples;
    j["mirrored"] = p.mirrored;
    return j.dump(1) + "\n";
}

Pattern pattern_from_json(const std::string& path, const std::string& text) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        fail_at_byte(path, e.byte, "not valid JSON");
    }
    try {
        if (j.at("format") != "kinedex-pattern") fail_in_file(path, "not a kinedex pattern (format)");
        if (j.at("version") != 1)
            fail_in_file(path, "pattern version " + j.at("version").dump() + ", this kinedex reads 1");
        Pattern p;
        p.name = j.at("name").get<std::string>();
        p.examples = j.value("examples", std::vector<std::string>{});
        p.mirrored = j.value("mirrored", false);
        // Files written before the field hold motion templates.
        const std::string kind = j.value("kind", std::string("motion_template"));
        if (kind == "segments") {
            p.body = read_segment_fields(path, j);
            return p;
        }
        if (kind != "motion_template") fail_in_file(path, "unknown kind '" + kind + "' (motion_template or segments)");
        MotionTemplate& t = *p.motion_template();
        // Files written before the field are in the 31-feature set.
        const std::string set = j.value("feature_set", std::string(feature_set_name(PatternFeatures::relational31)));
        const auto features = parse_pattern_features(set);
        if (!features) fail_in_file(path, "unknown feature_set '" + set + "' (relational31 or templates39)");
        t.features = *features;
        const int count = feature_count(t.features);
        for (const auto& col : j.at("template")) {
            if (static_cast<int>(col.size()) != count)
                fail_in_file(path, "template column without " + std::to_string(count) + " values (" + set + ")");
            std::array<float, kMaxPatternFeatures> c{};
            for (int f = 0; f < count; ++f) c[f] = col[f].get<float>();
            t.mt.push_back(c);
        }
        if (t.mt.empty()) fail_in_file(path, "empty template");
        t.threshold = j.at("threshold").get<float>();
        t.min_seconds = j.at("duration_s")[0].get<double>();
        t.max_seconds = j.at("duration_s")[1].get<double>();
        t.example_distances = j.value("example_distances", std::vector<float>{});
        t.gray_delta = j.value("gray_delta", 0.1f);  // files written before the field used 0.1
        if (!(t.gray_delta >= 0 && t.gray_delta < 0.5f)) fail_in_file(path, "gray_delta must lie in [0, 0.5)");
        quantize(t, t.gray_delta);
        return p;
    } catch (const nlohmann::json::exception& e) {
        fail_in_file(path, std::string("malformed pattern: ") + e.what());
    }
}

}  // namespace kinedex
