// A query by example and a pattern search of an index, with the JSON that `kinedex query
// --json` and `kinedex search --json` print: the web page's library endpoints answer with the
// same objects.
#pragma once
#include <array>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/offline/library_search.hpp"
#include "kinedex/core/runtime/query_mode.hpp"

namespace kinedex::cli {

struct LibraryAnswer {
    std::vector<Hit> hits;
    std::size_t elements = 0;  // the query's segments
    double micros = 0;
    nlohmann::json json;  // {"hits": [...], "stats": {...}}
};
// Throws InputError naming `db` for a set the index lacks.
LibraryAnswer query_library(const Index& index, const std::string& db, std::span<const FrameCodes> example,
                            const std::array<FeatureCode, kSetCount>& masks, QueryMode mode);

struct SearchAnswer {
    std::vector<LibraryHit> hits;
    double micros = 0;
    nlohmann::json json;
};
// Throws InputError naming `db` for an index that lacks what a pattern needs.
SearchAnswer search_patterns(const Index& index, const std::string& db, std::span<const Pattern> patterns,
                             TemplateGating gating = TemplateGating::exhaustive);

}  // namespace kinedex::cli
