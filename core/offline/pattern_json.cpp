#include "kinedex/core/offline/pattern_json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <variant>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/json_fields.hpp"
#include "kinedex/core/offline/segment_pattern_json.hpp"
#include "kinedex/core/offline/text.hpp"

namespace kinedex {

PatternOscRoute osc_route_from_json(const std::string& path, const nlohmann::json& j, const std::string& where) {
    const JsonFields osc(path, j, where);
    PatternOscRoute r;
    r.address = osc.text_or("address", "");
    if (!r.address.empty() && r.address[0] != '/') osc.fail("address", "must start with '/'");
    if (!osc.has("args")) return r;
    const nlohmann::json& args = osc.at("args");
    if (!args.is_array()) osc.fail("args", "must be an array");
    r.args.emplace();
    for (std::size_t i = 0; i < args.size(); ++i) {
        const nlohmann::json& v = args[i];
        const std::string item = fmt::format("args[{}]", i);
        if (v.is_number_integer()) {
            if (v.is_number_unsigned() ? v.get<std::uint64_t>() > 2147483647u
                                       : v.get<std::int64_t>() < -2147483648LL || v.get<std::int64_t>() > 2147483647LL)
                osc.fail(item, "is a whole number beyond OSC's int32");
            r.args->emplace_back(static_cast<std::int32_t>(v.get<std::int64_t>()));
        } else if (v.is_number_float()) {
            r.args->emplace_back(v.get<float>());
        } else if (v.is_string()) {
            r.args->emplace_back(v.get<std::string>());
        } else if (v.is_boolean()) {
            r.args->emplace_back(v.get<bool>());
        } else {
            osc.fail(item, std::string("must be a number, a string, true or false, got ") + v.type_name());
        }
    }
    return r;
}

nlohmann::json osc_route_to_json(const PatternOscRoute& r) {
    nlohmann::json j = nlohmann::json::object();
    if (!r.address.empty()) j["address"] = r.address;
    if (r.args) {
        j["args"] = nlohmann::json::array();
        for (const PatternOscArg& a : *r.args) std::visit([&](const auto& v) { j["args"].push_back(v); }, a);
    }
    return j;
}

namespace {

PatternOsc osc_routes(const std::string& path, const nlohmann::json& j) {
    PatternOsc out;
    out.plain = osc_route_from_json(path, j, "osc.");
    for (const auto& [name, value] : j.items())
        if (value.is_object()) out.named[name] = osc_route_from_json(path, value, "osc." + name + ".");
    return out;
}

// "midi": {"channel": 1-16, "note": 0-127, "velocity": 0-127, "length_s": S, "cc": 0-127},
// every member optional, no others (a misspelt one would be ignored without a word).
PatternMidi midi_cue(const std::string& path, const nlohmann::json& j) {
    const JsonFields midi(path, j, "midi.");
    static constexpr const char* kMembers[] = {"channel", "note", "velocity", "length_s", "cc"};
    for (const auto& [name, value] : j.items())
        if (std::find(std::begin(kMembers), std::end(kMembers), name) == std::end(kMembers))
            midi.fail(name, "is not a MIDI cue's (channel, note, velocity, length_s, cc)");
    auto whole = [&](const char* name, int lo, int hi) -> std::optional<int> {
        if (!midi.has(name)) return std::nullopt;
        const double v = midi.number(name, lo, hi);
        if (v != std::floor(v)) midi.fail(name, fmt::format("must be a whole number, got {:g}", v));
        return static_cast<int>(v);
    };
    PatternMidi m;
    m.channel = whole("channel", 1, 16);
    m.note = whole("note", 0, 127);
    m.velocity = whole("velocity", 0, 127);
    m.cc = whole("cc", 0, 127);
    if (midi.has("length_s")) {
        m.length_s = midi.number("length_s", 0, kMaxPatternSeconds);
        if (*m.length_s <= 0) midi.fail("length_s", "must be above 0 seconds, got 0");
    }
    return m;
}

}  // namespace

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
    j["max_warp"] = t.max_warp;
    j["example_distances"] = t.example_distances;
    j["examples"] = p.examples;
    j["mirrored"] = p.mirrored;
    return j.dump(1) + "\n";
}

PatternFile pattern_file_from_json(const std::string& path, const std::string& text) {
    if (text.size() > kMaxPatternFileBytes)
        fail_in_file(path, fmt::format("{} bytes, a pattern file holds at most {}", text.size(), kMaxPatternFileBytes));
    const nlohmann::json j = parse_json_file(path, text);
    const JsonFields f(path, j);
    if (f.text("format") != "kinedex-pattern") fail_in_file(path, "not a kinedex pattern (format)");
    const double version = f.number("version", 0, 1e9);
    if (version != 1) fail_in_file(path, fmt::format("pattern version {:g}, this kinedex reads 1", version));
    PatternFile file;
    if (f.has("osc")) file.osc = osc_routes(path, j.at("osc"));
    if (f.has("midi")) file.midi = midi_cue(path, j.at("midi"));
    Pattern& p = file.pattern;
    p.name = f.text("name");
    if (p.name.empty()) f.fail("name", "is empty");
    p.examples = f.texts_or("examples");
    p.mirrored = f.flag_or("mirrored", false);
    // Files written before the field hold motion templates.
    const std::string kind = f.text_or("kind", "motion_template");
    if (kind == "segments") {
        p.body = read_segment_fields(path, j);
        return file;
    }
    if (kind != "motion_template") f.fail("kind", "must be motion_template or segments, got '" + kind + "'");
    MotionTemplate& t = *p.motion_template();
    // Files written before the field are in the 31-feature set.
    const std::string set = f.text_or("feature_set", std::string(feature_set_name(PatternFeatures::relational31)));
    const auto features = parse_pattern_features(set);
    if (!features)
        f.fail("feature_set",
               "must be relational31, templates39, directional51, gestures20, gait11, gait12 or gestures22, got '" +
                   set + "'");
    t.features = *features;
    const int count = feature_count(t.features);
    const nlohmann::json& columns = f.at("template");
    if (!columns.is_array() || columns.empty()) f.fail("template", "must be a non-empty array of columns");
    if (columns.size() > kMaxTemplateColumns)
        f.fail("template",
               fmt::format("has {} columns, a pattern holds at most {}", columns.size(), kMaxTemplateColumns));
    for (std::size_t c = 0; c < columns.size(); ++c) {
        // The fraction of examples with each feature on.
        const std::vector<double> values = f.numbers_in(columns[c], fmt::format("template[{}]", c), 0, 1);
        if (static_cast<int>(values.size()) != count)
            f.fail(fmt::format("template[{}]", c),
                   fmt::format("must hold {} values ({}), has {}", count, set, values.size()));
        std::array<float, kMaxPatternFeatures> column{};
        for (int k = 0; k < count; ++k) column[k] = static_cast<float>(values[k]);
        t.mt.push_back(column);
    }
    t.threshold = static_cast<float>(f.number("threshold", 0, kMaxPatternDistance));
    const std::vector<double> duration = f.numbers("duration_s", 0, kMaxPatternSeconds);
    if (duration.size() != 2 || duration[0] > duration[1])
        f.fail("duration_s", "must be [shortest, longest] example duration in seconds");
    t.min_seconds = duration[0], t.max_seconds = duration[1];
    // Leave-one-out distances; none found is written as null (infinity).
    if (f.has("example_distances"))
        for (double d : f.numbers("example_distances", 0, kMaxPatternDistance, std::numeric_limits<double>::infinity()))
            t.example_distances.push_back(static_cast<float>(d));
    // Files written before the field were matched with the spec's steps.
    const double warp = f.number_or("max_warp", kSpecTemplateWarp, kSpecTemplateWarp, kMaxTemplateWarp);
    if (warp != std::floor(warp)) f.fail("max_warp", fmt::format("must be a whole number, got {:g}", warp));
    t.max_warp = static_cast<int>(warp);
    // Files written before the field used 0.1.
    const double gray = f.number_or("gray_delta", 0.1, 0, 0.4999);
    quantize(t, static_cast<float>(gray));
    return file;
}

Pattern pattern_from_json(const std::string& path, const std::string& text) {
    return pattern_file_from_json(path, text).pattern;
}

PatternFile read_pattern_file(const std::string& path) {
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (!ec && bytes > kMaxPatternFileBytes)
        fail_in_file(path, fmt::format("{} bytes, a pattern file holds at most {}", bytes, kMaxPatternFileBytes));
    return pattern_file_from_json(path, read_file(path));
}

}  // namespace kinedex
