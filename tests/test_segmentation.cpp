// F-segments against their definition, as properties over random feature sequences.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "core/segmentation.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

std::vector<FrameCodes> random_codes(const std::vector<int>& runs) {
    std::vector<FrameCodes> out;
    FeatureCode v = 0;
    for (int r : runs) {
        v = static_cast<FeatureCode>(v ^ (1u << (static_cast<unsigned>(r) % 11)) ^ (r & 0x7ff));
        for (int i = 0; i < 1 + std::abs(r) % 7; ++i) out.push_back({v, static_cast<FeatureCode>(v >> 1), static_cast<FeatureCode>(v & 0xff)});
    }
    return out;
}

RC_GTEST_PROP(Segmentation, SegmentsAreMaximalRunsCoveringEveryFrame, (std::vector<int> runs, std::uint16_t mask)) {
    auto codes = random_codes(runs);
    for (int s = 0; s < kSetCount; ++s) {
        const auto set = static_cast<FeatureSet>(s);
        SegmentSequence seq = segment(codes, set, mask);
        const FeatureCode m = static_cast<FeatureCode>(mask & full_mask(set));
        int next = 0;
        for (std::size_t i = 0; i < seq.size(); ++i) {
            RC_ASSERT(seq[i].start == next);
            RC_ASSERT(seq[i].length >= 1);
            for (int f = seq[i].start; f < seq[i].start + seq[i].length; ++f)
                RC_ASSERT(static_cast<FeatureCode>(codes[f][s] & m) == seq[i].code);
            if (i > 0) RC_ASSERT(seq[i].code != seq[i - 1].code);
            next += seq[i].length;
        }
        RC_ASSERT(next == static_cast<int>(codes.size()));
    }
}

TEST(Segmentation, SubsetSegmentsMergeRuns) {
    std::vector<FrameCodes> codes = {{1, 0, 0}, {3, 0, 0}, {3, 0, 0}, {2, 0, 0}, {0, 0, 0}};
    EXPECT_EQ(segment(codes, FeatureSet::lower).size(), 4u);
    auto only_bit0 = segment(codes, FeatureSet::lower, 1);
    ASSERT_EQ(only_bit0.size(), 2u);
    EXPECT_EQ(only_bit0[0], (Segment{0, 3, 1}));
    EXPECT_EQ(only_bit0[1], (Segment{3, 2, 0}));
}

}  // namespace
}  // namespace kinedex::test
