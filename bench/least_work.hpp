// The least DTW work any gate can do: a template's DTW must at least see the columns of
// each of its real matches, from the match's start to its fire. Summed over templates (a
// column counted once per template), it bounds what a prefilter can save, whatever its
// rule: the benches report it beside what the gates do. And the most that templates could
// share: a DTW row depends only on the rows before it, so templates with the same first
// rows could share those rows' cells (a prefix tree, as speech decoders share words).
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

// Distinct prefixes among `rows` (each sequence a template's rows): the rows a prefix tree
// over them would hold. Sorted, each sequence adds what it does not share with the one
// before it.
template <class Row>
std::int64_t distinct_prefixes(std::vector<std::vector<Row>> rows) {
    std::sort(rows.begin(), rows.end());
    std::int64_t prefixes = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        std::size_t shared = 0;
        if (i > 0)
            shared = static_cast<std::size_t>(
                std::mismatch(rows[i].begin(), rows[i].end(), rows[i - 1].begin(), rows[i - 1].end()).first -
                rows[i].begin());
        prefixes += static_cast<std::int64_t>(rows[i].size() - shared);
    }
    return prefixes;
}

}  // namespace kinedex::bench
