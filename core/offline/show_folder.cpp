#include "kinedex/core/offline/show_folder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>

#include "kinedex/core/offline/atomic_file.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/json_fields.hpp"
#include "kinedex/core/offline/poses_bvh.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/core/offline/wire_name.hpp"

namespace kinedex {

namespace fs = std::filesystem;

namespace {

// A field that is not one of `known` is refused by name: a misspelt field would otherwise
// be dropped silently at the next write.
void refuse_unknown(const std::string& path, const nlohmann::json& j, const std::string& where,
                    std::initializer_list<const char*> known) {
    for (const auto& item : j.items()) {
        const std::string& name = item.key();  // a name, not a structured binding: Clang 14 captures none
        if (std::none_of(known.begin(), known.end(), [&](const char* k) { return name == k; }))
            fail_in_file(path, "field '" + where + name + "' is not a field of a show file");
    }
}

std::vector<std::string> text_list(const std::string& path, const JsonFields& f, const nlohmann::json& j,
                                   const char* name, const std::string& where) {
    if (!f.has(name)) return {};
    const nlohmann::json& a = j.at(name);
    if (!a.is_array()) f.fail(name, "must be an array of strings");
    if (a.size() > kMaxShowTargets) f.fail(name, fmt::format("holds more than {} targets", kMaxShowTargets));
    std::vector<std::string> out;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (!a[i].is_string() || a[i].get<std::string>().empty())
            fail_in_file(path, fmt::format("field '{}{}[{}]' must be a non-empty string", where, name, i));
        out.push_back(a[i].get<std::string>());
    }
    return out;
}

int whole(const JsonFields& f, const char* name, double lo, double hi, int fallback) {
    if (!f.has(name)) return fallback;
    const double v = f.number(name, lo, hi);
    if (v != std::floor(v)) f.fail(name, "must be a whole number");
    return static_cast<int>(v);
}

ShowMidiCue midi_cue(const std::string& path, const nlohmann::json& j, const std::string& where) {
    const JsonFields f(path, j, where);
    refuse_unknown(path, j, where, {"channel", "note", "velocity", "length_s", "cc"});
    ShowMidiCue c;
    c.channel = whole(f, "channel", 1, 16, c.channel);
    c.note = whole(f, "note", 0, 127, c.note);
    c.velocity = whole(f, "velocity", 0, 127, c.velocity);
    c.length_s = f.number_or("length_s", c.length_s, 0.001, 60);
    if (f.has("cc")) c.cc = whole(f, "cc", 0, 127, 0);
    return c;
}

ShowPattern show_pattern(const std::string& path, const nlohmann::json& j, const std::string& where) {
    const JsonFields f(path, j, where);
    refuse_unknown(path, j, where, {"enabled", "sensitivity", "osc", "midi"});
    ShowPattern p;
    p.enabled = f.flag_or("enabled", true);
    p.sensitivity = f.number_or("sensitivity", 1, kMinSensitivity, kMaxSensitivity);
    if (f.has("osc")) {
        refuse_unknown(path, j.at("osc"), where + "osc.", {"address", "args"});
        p.osc = osc_route_from_json(path, j.at("osc"), where + "osc.");
    }
    if (f.has("midi")) p.midi = midi_cue(path, j.at("midi"), where + "midi.");
    return p;
}

std::string read_head(const fs::path& file, std::size_t lines_wanted_after_motion) {
    std::ifstream in(file);
    std::string out, line;
    std::size_t after = 0;
    bool motion = false;
    while (std::getline(in, line)) {
        out += line + "\n";
        if (motion && ++after >= lines_wanted_after_motion) break;
        if (line.rfind("MOTION", 0) == 0) motion = true;
    }
    return out;
}

bool is_take_id(const std::string& id) {
    return id.size() == 9 && id.rfind("take-", 0) == 0 && id.find_first_not_of("0123456789", 5) == std::string::npos;
}

std::string labels_text(const std::string& label) {
    return label.empty() ? "action\n" : "action\n" + label + "\n";
}

}  // namespace

std::optional<ShowMidiCue> free_midi_cue(const Show& s, const ShowMidiCue& first) {
    std::set<int> notes, ccs;
    for (const auto& [name, p] : s.patterns)
        if (p.midi && p.midi->channel == first.channel) {
            notes.insert(p.midi->note);
            if (p.midi->cc) ccs.insert(*p.midi->cc);
        }
    ShowMidiCue cue = first;
    while (cue.note <= 127 && notes.count(cue.note)) ++cue.note;
    if (cue.cc)
        while (*cue.cc <= 127 && ccs.count(*cue.cc)) ++*cue.cc;
    if (cue.note > 127 || (cue.cc && *cue.cc > 127)) return std::nullopt;
    return cue;
}

std::string show_to_json(const Show& s) {
    nlohmann::json j = {{"format", "kinedex-show"},
                        {"version", kShowVersion},
                        {"device", s.device},
                        {"armed", s.armed},
                        {"control_port", s.control_port}};
    j["outputs"] = {{"osc", s.outputs.osc},
                    {"osc_presets", s.outputs.osc_presets},
                    {"osc_address", s.outputs.osc_address},
                    {"continuous_hz", s.outputs.continuous_hz},
                    {"json", s.outputs.json}};
    if (s.outputs.midi)
        j["outputs"]["midi"] = {{"port", s.outputs.midi->port}, {"virtual_port", s.outputs.midi->virtual_port}};
    nlohmann::json patterns = nlohmann::json::object();
    for (const auto& [name, p] : s.patterns) {
        nlohmann::json q = {{"enabled", p.enabled}, {"sensitivity", p.sensitivity}};
        if (p.osc) q["osc"] = osc_route_to_json(*p.osc);
        if (p.midi) {
            q["midi"] = {{"channel", p.midi->channel},
                         {"note", p.midi->note},
                         {"velocity", p.midi->velocity},
                         {"length_s", p.midi->length_s}};
            if (p.midi->cc) q["midi"]["cc"] = *p.midi->cc;
        }
        patterns[name] = std::move(q);
    }
    j["patterns"] = std::move(patterns);
    return j.dump(2) + "\n";
}

Show show_from_json(const std::string& path, const std::string& text) {
    const nlohmann::json j = parse_json_file(path, text);
    const JsonFields f(path, j);
    refuse_unknown(path, j, "", {"format", "version", "device", "armed", "control_port", "outputs", "patterns"});
    if (f.text("format") != "kinedex-show") f.fail("format", "must be \"kinedex-show\"");
    const double version = f.number("version", 0, 1e9);
    if (version != kShowVersion)
        f.fail("version", fmt::format("is {:g}, this kinedex reads {}", version, kShowVersion));
    Show s;
    s.device = f.text_or("device", "");
    s.armed = f.flag_or("armed", true);
    s.control_port = whole(f, "control_port", 0, 65535, 0);
    if (f.has("outputs")) {
        const nlohmann::json& o = j.at("outputs");
        const JsonFields of(path, o, "outputs.");
        refuse_unknown(path, o, "outputs.", {"osc", "osc_presets", "osc_address", "continuous_hz", "json", "midi"});
        s.outputs.osc = text_list(path, of, o, "osc", "outputs.");
        s.outputs.osc_presets = text_list(path, of, o, "osc_presets", "outputs.");
        s.outputs.osc_address = of.text_or("osc_address", s.outputs.osc_address);
        if (s.outputs.osc_address.empty() || s.outputs.osc_address[0] != '/')
            of.fail("osc_address", "must start with '/'");
        s.outputs.continuous_hz = of.number_or("continuous_hz", 0, 0, kMaxShowContinuousHz);
        s.outputs.json = of.flag_or("json", false);
        if (of.has("midi")) {
            const nlohmann::json& m = o.at("midi");
            const JsonFields mf(path, m, "outputs.midi.");
            refuse_unknown(path, m, "outputs.midi.", {"port", "virtual_port"});
            ShowMidiOutput out;
            out.port = mf.text_or("port", out.port);
            if (out.port.empty()) mf.fail("port", "is empty");
            out.virtual_port = mf.flag_or("virtual_port", true);
            s.outputs.midi = out;
        }
    }
    if (f.has("patterns")) {
        const nlohmann::json& ps = j.at("patterns");
        if (!ps.is_object()) f.fail("patterns", "must be an object of patterns by name");
        for (const auto& [name, value] : ps.items()) {
            if (!is_wire_safe_name(name))
                fail_in_file(path, "field 'patterns." + name +
                                       "': a pattern's name may not hold a space, # * , / ? [ ] "
                                       "{ } or a control character (docs/osc.md)");
            s.patterns[name] = show_pattern(path, value, "patterns." + name + ".");
        }
    }
    return s;
}

bool is_take_label(const std::string& label) {
    return label.empty() || (label.size() <= 64 && is_wire_safe_name(label) && label.find('\t') == std::string::npos);
}

ShowFolder::ShowFolder(fs::path dir) : dir_(std::move(dir)) {
    for (const fs::path& d : {dir_, patterns_dir(), takes_dir()}) {
        std::error_code ec;
        fs::create_directories(d, ec);
        if (ec || !fs::is_directory(d))
            throw InputError(d.string() + ": cannot make the folder (" + ec.message() + ")");
    }
}

Show ShowFolder::read_show() const {
    if (!fs::exists(show_file())) return Show{};
    return show_from_json(show_file().string(), read_file(show_file().string()));
}

void ShowFolder::write_show(const Show& show) const {
    write_file_atomic(show_file().string(), show_to_json(show));
}

std::vector<std::string> ShowFolder::pattern_files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(patterns_dir()))
        if (e.is_regular_file() && e.path().extension() == ".json") out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

std::string ShowFolder::write_pattern(const Pattern& p) const {
    if (!is_wire_safe_name(p.name)) throw InputError("pattern '" + p.name + "': not a name that is safe on the wire");
    const std::string path = (patterns_dir() / (p.name + ".json")).string();
    write_file_atomic(path, pattern_to_json(p));
    return path;
}

std::vector<TakeInfo> ShowFolder::takes() const {
    std::vector<TakeInfo> out;
    for (const auto& e : fs::directory_iterator(takes_dir())) {
        const std::string id = e.path().stem().string();
        if (!e.is_regular_file() || e.path().extension() != ".bvh" || !is_take_id(id)) continue;
        TakeInfo t{id, "", 0, 0};
        const fs::path labels = takes_dir() / (id + ".labels.tsv");
        if (fs::exists(labels)) {
            const std::string text = read_file(labels.string());
            const auto first = text.find('\n');
            if (first != std::string::npos && first + 1 < text.size())
                t.label = text.substr(first + 1, text.find('\n', first + 1) - first - 1);
        }
        const std::string head = read_head(e.path(), 2);
        if (const auto at = head.find("Frames:"); at != std::string::npos) t.frames = std::atoi(head.c_str() + at + 7);
        if (const auto at = head.find("Frame Time:"); at != std::string::npos) {
            const double dt = std::atof(head.c_str() + at + 11);
            t.fps = dt > 0 ? std::round(1.0 / dt * 1000) / 1000 : 0;
        }
        out.push_back(std::move(t));
    }
    std::sort(out.begin(), out.end(), [](const TakeInfo& a, const TakeInfo& b) { return a.id < b.id; });
    return out;
}

TakeInfo ShowFolder::save_take(const Poses& poses, const std::string& label) const {
    if (!is_take_label(label)) throw InputError("a take's label '" + label + "' is not a name safe on the wire");
    int next = 1;
    for (const TakeInfo& t : takes()) next = std::max(next, std::atoi(t.id.c_str() + 5) + 1);
    // A labels file left by a take deleted half-way would label this one: the number after it.
    while (fs::exists(takes_dir() / fmt::format("take-{:04d}.labels.tsv", next))) ++next;
    if (next > 9999) throw InputError(takes_dir().string() + ": 9999 takes already: delete some");
    const std::string id = fmt::format("take-{:04d}", next);
    // The motion first: a kill before the labels file leaves an unlabelled take, not a label of nothing.
    write_file_atomic((takes_dir() / (id + ".bvh")).string(), format_poses_bvh(poses));
    write_file_atomic((takes_dir() / (id + ".labels.tsv")).string(), labels_text(label));
    return {id, label, poses.frames, poses.fps};
}

std::string ShowFolder::take_file(const std::string& id) const {
    const fs::path file = takes_dir() / (id + ".bvh");
    if (!is_take_id(id) || !fs::is_regular_file(file)) throw InputError("no take '" + id + "'");
    return file.string();
}

void ShowFolder::label_take(const std::string& id, const std::string& label) const {
    take_file(id);
    if (!is_take_label(label)) throw InputError("a take's label '" + label + "' is not a name safe on the wire");
    write_file_atomic((takes_dir() / (id + ".labels.tsv")).string(), labels_text(label));
}

void ShowFolder::delete_take(const std::string& id) const {
    const fs::path bvh = take_file(id);
    // The motion first: a kill between leaves a labels file of nothing, which the listing ignores.
    fs::remove(bvh);
    fs::remove(takes_dir() / (id + ".labels.tsv"));
}

}  // namespace kinedex
