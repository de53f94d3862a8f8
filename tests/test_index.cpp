// The index against the brute-force scan, in every mode; the index file's integrity checks.
#include <random>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/index_frames.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/query.hpp"
#include "kinedex/core/offline/segment_pattern_search.hpp"
#include "kinedex/core/runtime/segment_pattern.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {
namespace {

void expect_same_hits(const SetIndex& set, const Query& q, std::size_t& total) {
    auto fast = run_query(set, q), slow = scan_query(set, q);
    ASSERT_EQ(fast.size(), slow.size());
    for (std::size_t i = 0; i < fast.size(); ++i) ASSERT_TRUE(fast[i] == slow[i]) << "hit " << i;
    total += fast.size();
    // Into a caller-owned vector that still holds another query's hits: cleared, then the same.
    std::vector<Hit> reused(3, Hit{7, 1, 2, 1, 0.0});
    run_query(set, q, reused);
    ASSERT_TRUE(reused == fast);
    scan_query(set, q, reused);
    ASSERT_TRUE(reused == slow);
}

TEST(Index, EveryModeEqualsTheScanOnRandomSequences) {
    std::mt19937 rng(7);
    auto motions = random_motions(rng, 40);
    Index index = build_index(motions);
    std::size_t hits = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const auto& src = motions[rng() % motions.size()];
        const int len = 5 + static_cast<int>(rng() % 40);  // motions have at least 50 frames
        const int start = static_cast<int>(rng() % (src.codes.size() - len));
        std::span<const FrameCodes> clip(src.codes.data() + start, len);
        const auto set = static_cast<FeatureSet>(trial % kSetCount);
        const SetIndex& si = index.sets[static_cast<int>(set)];
        expect_same_hits(si, query_from_example(clip, set, full_mask(set), QueryMode::exact), hits);
        const auto mask = static_cast<FeatureCode>(rng() & full_mask(set) & 0x7);
        if (mask == 0) continue;
        expect_same_hits(si, query_from_example(clip, set, mask, QueryMode::fuzzy), hits);
        expect_same_hits(si, query_from_example(clip, set, mask, QueryMode::adaptive), hits);
    }
    EXPECT_GT(hits, 1000u) << "the trials must find hits to compare";
}

// Exact queries of every length from 1 to 80 segments (long ones compare four codes at a
// time, the longest code by code again) on motions that are copies of one sequence, each
// with one segment changed, so that a query nearly matches in every motion and a code the
// comparison skipped would show; some end at the last segment of the last motion, where
// the code table ends.
TEST(Index, LongExactQueriesEqualTheScan) {
    std::mt19937 rng(13);
    std::vector<FeatureCode> base(100);
    for (auto& c : base) c = static_cast<FeatureCode>(rng() % 4);
    for (std::size_t i = 1; i < base.size(); ++i)
        if (base[i] == base[i - 1]) base[i] = static_cast<FeatureCode>((base[i] + 1) % 4);
    std::vector<MotionFeatures> motions;
    for (int m = 0; m < 60; ++m) {
        std::vector<FeatureCode> seq = base;
        seq[rng() % seq.size()] = 7;  // no neighbour has it
        MotionFeatures mf;
        mf.motion.path = std::to_string(m);
        for (FeatureCode c : seq)
            for (int f = 0; f < 3; ++f) mf.codes.push_back({c, c, c});
        mf.motion.frames = static_cast<std::int32_t>(mf.codes.size());
        motions.push_back(std::move(mf));
    }
    Index index = build_index(motions);
    std::size_t hits = 0;
    const SetIndex& si = index.sets[0];
    for (std::size_t n = 1; n <= 80; ++n)
        for (std::size_t at : {rng() % (base.size() - n + 1), base.size() - n}) {
            Query q;
            q.set = FeatureSet::lower;
            q.mode = QueryMode::exact;
            for (std::size_t k = 0; k < n; ++k) q.elements.push_back({{base[at + k]}});
            expect_same_hits(si, q, hits);
        }
    EXPECT_GT(hits, 1000u);
}

// The tables that confirm candidates (codes, starts) are derived state: rebuilt when motions
// are appended and when an index is read back, so queries there still equal the scan.
TEST(Index, AppendedAndReloadedIndexesAnswerAsTheScan) {
    std::mt19937 rng(11);
    auto motions = random_motions(rng, 20);
    Index index = build_index(std::vector<MotionFeatures>(motions.begin(), motions.begin() + 10));
    append_to_index(index, std::vector<MotionFeatures>(motions.begin() + 10, motions.end()));
    const Index reloaded = decode_index("reloaded.kdx", encode_index(index));
    std::size_t hits = 0;
    for (int trial = 0; trial < 60; ++trial) {
        const auto& src = motions[10 + rng() % 10];  // clips of the appended motions
        const int len = 5 + static_cast<int>(rng() % 30);
        std::span<const FrameCodes> clip(src.codes.data() + rng() % (src.codes.size() - len), len);
        const auto set = static_cast<FeatureSet>(trial % kSetCount);
        for (const Index* ix : {static_cast<const Index*>(&index), &reloaded}) {
            const SetIndex& si = ix->sets[static_cast<int>(set)];
            expect_same_hits(si, query_from_example(clip, set, full_mask(set), QueryMode::exact), hits);
            expect_same_hits(si, query_from_example(clip, set, 0x3, QueryMode::fuzzy), hits);
        }
    }
    EXPECT_GT(hits, 200u);
}

TEST(Index, AQueryOutsideItsSetIsRefused) {
    std::mt19937 rng(5);
    const Index index = build_index(random_motions(rng, 3));
    Query q;
    q.set = FeatureSet::mixed;  // 8 features: codes below 256
    q.mode = QueryMode::exact;
    q.elements = {QueryElement{{1}}, QueryElement{{256}}};
    EXPECT_THROW(run_query(index.sets[2], q), Error);
}

TEST(Index, ExactHitsOfAClipIncludeTheClipItself) {
    std::mt19937 rng(3);
    auto motions = random_motions(rng, 5);
    Index index = build_index(motions);
    // A clip cut on segment boundaries of motion 2 must be found at its own place.
    const SetIndex& si = index.sets[0];
    const SegmentSequence& seq = si.segments[2];
    ASSERT_GT(seq.size(), 6u);
    const int a = seq[2].start, b = seq[5].start + seq[5].length;
    auto q = query_from_example(std::span(motions[2].codes).subspan(a, b - a), FeatureSet::lower,
                                full_mask(FeatureSet::lower), QueryMode::exact);
    ASSERT_EQ(q.elements.size(), 4u);
    auto hits = run_query(si, q);
    EXPECT_NE(std::find(hits.begin(), hits.end(), Hit{2, a, b, seq[5].start, 0}), hits.end());
    for (const Hit& h : hits) EXPECT_LE(h.end, index.motions[h.motion].frames) << "no hit crosses a motion boundary";
}

TEST(Index, AdaptiveEqualsScanOnRealClips) {
    KINEDEX_REQUIRE_DATA();
    std::vector<MotionFeatures> motions;
    for (const auto& f : expand_motion_paths({data_dir() + "/hdm05/train/10", data_dir() + "/hdm05/train/6"})) {
        LoadedMotion lm = load_motion(f);
        motions.push_back({{f, lm.poses.frames, lm.poses.fps}, compute_features(lm.poses, lm.units), {}, {}});
    }
    Index index = build_index(motions);
    std::size_t hits = 0;
    std::mt19937 rng(1);
    for (int trial = 0; trial < 60; ++trial) {
        const auto& src = motions[rng() % motions.size()];
        const auto set = static_cast<FeatureSet>(trial % kSetCount);
        const auto mask = static_cast<FeatureCode>(rng() & full_mask(set));
        std::span<const FrameCodes> clip(src.codes);
        const SetIndex& si = index.sets[static_cast<int>(set)];
        expect_same_hits(si, query_from_example(clip, set, full_mask(set), QueryMode::exact), hits);
        if (mask == 0) continue;
        expect_same_hits(si, query_from_example(clip, set, mask, QueryMode::fuzzy), hits);
        expect_same_hits(si, query_from_example(clip, set, mask, QueryMode::adaptive), hits);
    }
    EXPECT_GT(hits, 60u);
}

TEST(IndexFile, RoundTripAppendAndCompactness) {
    std::mt19937 rng(5);
    auto motions = random_motions(rng, 30);
    Index index = build_index(motions);
    std::string bytes = encode_index(index);
    Index back = decode_index("x.kdx", bytes);
    ASSERT_EQ(back.motions.size(), index.motions.size());
    for (int s = 0; s < kSetCount; ++s) {
        EXPECT_EQ(back.sets[s].entries, index.sets[s].entries);
        EXPECT_EQ(back.sets[s].segments, index.sets[s].segments);
    }
    // The 39-feature runs give back every frame.
    ASSERT_TRUE(back.has_templates);
    EXPECT_EQ(back.templates, index.templates);
    for (std::uint32_t m = 0; m < motions.size(); ++m) EXPECT_EQ(template_frames_of(back, m), motions[m].templates);
    std::size_t segments = 0, runs = 0;
    for (const auto& s : index.sets) segments += s.segment_count();
    for (const auto& r : index.templates) runs += r.size();
    EXPECT_LE(bytes.size() - template_section_bytes(index), 12 * segments) << "at most 12 bytes per segment";
    EXPECT_LE(template_section_bytes(index), 3 * runs) << "a run of one or two changes costs two or three bytes";
    // Appending keeps the old motions' lists as they were, in front.
    std::vector<MotionFeatures> first(motions.begin(), motions.begin() + 20), rest(motions.begin() + 20, motions.end());
    Index grown = build_index(first);
    append_to_index(grown, rest);
    for (int s = 0; s < kSetCount; ++s) EXPECT_EQ(grown.sets[s].entries, index.sets[s].entries);
    // Segments computed by the caller (as `kinedex index` does on its threads) give the same index.
    std::vector<MotionFeatures> presegmented = motions;
    for (auto& m : presegmented) segment_all_sets(m);
    const Index same = build_index(presegmented);
    for (int s = 0; s < kSetCount; ++s) {
        EXPECT_EQ(same.sets[s].segments, index.sets[s].segments);
        EXPECT_EQ(same.sets[s].entries, index.sets[s].entries);
    }
    EXPECT_EQ(grown.templates, index.templates);
    // Motions without their 39 features (an index written before them) drop the runs.
    std::vector<MotionFeatures> bare = rest;
    for (auto& m : bare) m.templates.clear();
    append_to_index(grown, bare);
    EXPECT_FALSE(grown.has_templates);
    EXPECT_THROW(template_frames_of(grown, 0), Error);
}

TEST(IndexFile, DamagedFilesAreRefused) {
    std::mt19937 rng(9);
    std::string bytes = encode_index(build_index(random_motions(rng, 3)));
    auto message = [](const std::string& b) {
        try {
            decode_index("db.kdx", b);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    std::string flipped = bytes;
    flipped[flipped.size() / 2] ^= 0x20;
    EXPECT_NE(message(flipped).find("checksum mismatch"), std::string::npos) << message(flipped);
    EXPECT_NE(message(bytes.substr(0, bytes.size() - 7)).find("truncated"), std::string::npos);
    std::string version = bytes;
    version[8] = 9;
    EXPECT_NE(message(version).find("db.kdx: byte 8: index format version 9"), std::string::npos) << message(version);
    EXPECT_NE(message("hello").find("bad magic"), std::string::npos);
    // Every truncation is refused cleanly.
    for (std::size_t n = 0; n < bytes.size(); n += 7) EXPECT_NE(message(bytes.substr(0, n)), "") << n;
}

}  // namespace
}  // namespace kinedex::test
