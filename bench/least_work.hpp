// The least DTW work any gate can do: a template's DTW must at least see the columns of
// each of its real matches, from the match's start to its fire. Summed over templates (a
// column counted once per template), it bounds what a prefilter can save, whatever its
// rule: the benches report it beside what the gates do.
#pragma once
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace kinedex::bench {

// Columns covered by the spans [start, fire] (in columns, inclusive), each counted once.
inline std::int64_t covered_columns(std::vector<std::pair<std::int64_t, std::int64_t>> spans) {
    std::sort(spans.begin(), spans.end());
    std::int64_t covered = 0, reached = -1;  // columns up to `reached` counted
    for (const auto& [start, fire] : spans) {
        const std::int64_t from = std::max(start, reached + 1);
        if (fire >= from) covered += fire - from + 1;
        reached = std::max(reached, fire);
    }
    return covered;
}

}  // namespace kinedex::bench
