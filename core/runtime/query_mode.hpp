// How a sequence of feature vectors is matched against segments (spec §7.2-7.3), shared
// by index queries (offline) and segment patterns (both paths).
#pragma once
#include <optional>
#include <string_view>

namespace kinedex {

// exact: one segment per element, every feature; fuzzy: one segment per element, some
// features don't care; adaptive: each element absorbs a run of segments.
enum class QueryMode { exact, fuzzy, adaptive };

inline std::string_view query_mode_name(QueryMode m) {  // "exact", "fuzzy", "adaptive"
    constexpr std::string_view kNames[] = {"exact", "fuzzy", "adaptive"};
    return kNames[static_cast<int>(m)];
}
inline std::optional<QueryMode> parse_query_mode(std::string_view name) {
    for (QueryMode m : {QueryMode::exact, QueryMode::fuzzy, QueryMode::adaptive})
        if (query_mode_name(m) == name) return m;
    return std::nullopt;
}

}  // namespace kinedex
