// The benches' counts of the least work any matcher could do (bench/least_work.hpp), on
// hand-counted cases: the design notes' floors are read from them.
#include <gtest/gtest.h>

#include "bench/least_work.hpp"

namespace kinedex::bench {
namespace {

TEST(LeastWork, OverlappingSpansCoverEachColumnOnce) {
    // Columns 0-3 and 2-5 cover 0-5 (six), and 8 one more; out of order on purpose.
    EXPECT_EQ(covered_columns({{2, 5}, {0, 3}, {8, 8}}), 7);
    EXPECT_EQ(covered_columns({{1, 9}, {3, 4}}), 9);  // one span inside another
    EXPECT_EQ(covered_columns({}), 0);
}

TEST(LeastWork, DistinctPrefixesAreTheNodesOfAPrefixTree) {
    // 1-2-3, 1-2-4 and 1-5 have the prefixes 1, 1-2, 1-2-3, 1-2-4 and 1-5; given out of
    // order, as a scan without sorting would count 1-2-4 against 1-5.
    EXPECT_EQ(distinct_prefixes<int>({{1, 2, 3}, {1, 5}, {1, 2, 4}}), 5);
    // A repeated sequence adds nothing, one that begins another adds its own rows once.
    EXPECT_EQ(distinct_prefixes<int>({{1, 2, 3}, {1, 2, 3}, {1, 2}}), 3);
    EXPECT_EQ(distinct_prefixes<int>({{7}, {8}, {9, 9}}), 4);  // nothing shared
}

}  // namespace
}  // namespace kinedex::bench
