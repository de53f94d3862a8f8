#include "kinedex/core/offline/labels.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/text.hpp"

namespace kinedex {
namespace {

std::vector<std::string> split_tabs(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    for (std::string field; std::getline(ss, field, '\t');) out.push_back(field);
    return out;
}

int column(const std::vector<std::string>& header, std::initializer_list<const char*> names) {
    for (std::size_t i = 0; i < header.size(); ++i)
        for (const char* n : names)
            if (header[i] == n) return static_cast<int>(i);
    return -1;
}

}  // namespace

std::vector<LabelledClip> read_labels(const std::string& path) {
    const std::string text = read_file(path);
    std::stringstream lines(text);
    std::string line;
    int number = 1;
    if (!std::getline(lines, line)) fail_in_file(path, "empty labels file");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> header = split_tabs(line);
    const int file = column(header, {"file", "path"}), label = column(header, {"label", "action", "class"}),
              start = column(header, {"start"}), end = column(header, {"end"}),
              performer = column(header, {"actor", "performer"});
    if (label < 0 || (start < 0) != (end < 0))
        fail_in_file(path,
                     "line 1: expected a header with file, start, end, label (kinedex record), action, start, "
                     "end (kinedex sim) or path, class (HDM05)");
    const std::filesystem::path folder = std::filesystem::path(path).parent_path();
    // A sim labels file labels the motion beside it.
    std::string beside;
    if (file < 0) {
        std::string stem = std::filesystem::path(path).filename().string();
        const std::string suffix = ".labels.tsv";
        if (stem.size() <= suffix.size() || stem.substr(stem.size() - suffix.size()) != suffix)
            fail_in_file(path, "line 1: no file column, and the name is not MOTION.labels.tsv");
        stem.resize(stem.size() - suffix.size());
        for (const char* ext : {".bvh", ".amc"})
            if (std::filesystem::exists(folder / (stem + ext))) beside = (folder / (stem + ext)).string();
        if (beside.empty()) fail_in_file(path, "no " + stem + ".bvh or " + stem + ".amc beside it");
    }
    std::vector<LabelledClip> out;
    while (std::getline(lines, line)) {
        ++number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        const std::vector<std::string> f = split_tabs(line);
        const auto need = static_cast<std::size_t>(std::max({file, label, start, end, performer}) + 1);
        if (f.size() < need)
            fail_in_file(path, "line " + std::to_string(number) + ": " + std::to_string(f.size()) +
                                   " fields, expected " + std::to_string(need));
        std::string clip = file >= 0 ? (folder / f[static_cast<std::size_t>(file)]).string() : beside;
        if (start >= 0) {
            double s = 0, e = 0;
            if (!parse_number(f[static_cast<std::size_t>(start)], s) ||
                !parse_number(f[static_cast<std::size_t>(end)], e) || s < 0 || e <= s || s != static_cast<long>(s) ||
                e != static_cast<long>(e))
                fail_in_file(path, "line " + std::to_string(number) + ": start and end must be frames, start < end");
            clip += "@" + f[static_cast<std::size_t>(start)] + ":" + f[static_cast<std::size_t>(end)];
        }
        out.push_back({clip, f[static_cast<std::size_t>(label)],
                       performer >= 0 ? f[static_cast<std::size_t>(performer)] : std::string()});
    }
    return out;
}

}  // namespace kinedex
