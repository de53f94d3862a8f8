#include "cli/library_json.hpp"

#include <chrono>
#include <stdexcept>

#include "cli/options.hpp"
#include "kinedex/core/offline/error.hpp"

namespace kinedex::cli {

namespace {
double micros_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

LibraryAnswer query_library(const Index& index, const std::string& db, std::span<const FrameCodes> example,
                            const std::array<FeatureCode, kSetCount>& masks, QueryMode mode) {
    LibraryAnswer a;
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < kSetCount; ++s)
        if (masks[s] && !index.sets[s].present)
            throw InputError(db + ": the index has no " + std::string(kSetNames[s]) + " set");
    a.hits = query_by_example(index, example, masks, mode, &a.elements);
    a.micros = micros_since(t0);
    a.json["hits"] = nlohmann::json::array();
    for (const Hit& h : a.hits)
        a.json["hits"].push_back(hit_json(index.motions[h.motion], h.start, h.end, h.fire, "example", h.score));
    a.json["stats"] = {{"micros", a.micros}, {"hits", a.hits.size()}, {"query_segments", a.elements}};
    return a;
}

SearchAnswer search_patterns(const Index& index, const std::string& db, std::span<const Pattern> patterns,
                             TemplateGating gating) {
    SearchAnswer a;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        a.hits = search_library(index, patterns, gating);
    } catch (const Error& e) {
        throw InputError(db + ": " + e.what());
    }
    a.micros = micros_since(t0);
    a.json["hits"] = nlohmann::json::array();
    for (const LibraryHit& f : a.hits) {
        const Pattern& p = patterns[f.pattern];
        a.json["hits"].push_back(hit_json(index.motions[f.motion], f.start, f.end, f.fire,
                                          p.name + (p.mirrored ? "@mirrored" : ""), f.score));
        a.json["hits"].back()["rank"] = f.rank;
    }
    a.json["stats"] = {{"micros", a.micros}, {"hits", a.hits.size()}, {"motions", index.motions.size()}};
    return a;
}

}  // namespace kinedex::cli
