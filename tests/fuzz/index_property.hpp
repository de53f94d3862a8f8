// What a decoded index must satisfy, whatever file it came from: its queries equal the
// brute-force scan, every motion's frames can be read back, and it encodes to a file that
// decodes to the same segments.
#pragma once
#include "kinedex/core/offline/index_file.hpp"
#include "kinedex/core/offline/index_frames.hpp"
#include "kinedex/core/offline/query.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace kinedex::fuzz {

inline void check_index(const Index& index) {
    for (int s = 0; s < kSetCount; ++s) {
        const SetIndex& set = index.sets[s];
        if (!set.present) continue;
        for (std::size_t m = 0; m < set.segments.size() && m < 3; ++m) {
            const SegmentSequence& seq = set.segments[m];
            if (seq.size() < 2) continue;
            for (QueryMode mode : {QueryMode::exact, QueryMode::fuzzy, QueryMode::adaptive}) {
                Query q;
                q.set = static_cast<FeatureSet>(s);
                q.mode = mode;
                for (std::size_t k = 0; k < 2; ++k)
                    q.elements.push_back(mode == QueryMode::fuzzy
                                             ? element_from_mask(q.set, FeatureCode{1}, seq[k].code)
                                             : QueryElement{{seq[k].code}});
                if (mode == QueryMode::adaptive && seq[0].code == seq[1].code) continue;
                if (run_query(set, q) != scan_query(set, q)) property_failed("run_query differs from scan_query");
            }
        }
    }
    const bool all_sets = index.sets[0].present && index.sets[1].present && index.sets[2].present;
    for (std::uint32_t m = 0; m < index.motions.size() && all_sets; ++m)
        if (frames_of(index, m).size() != static_cast<std::size_t>(index.motions[m].frames))
            property_failed("frames_of gives another frame count");
    const Index again = decode_index("again.kdx", encode_index(index));
    for (int s = 0; s < kSetCount; ++s)
        if (again.sets[s].segments != index.sets[s].segments) property_failed("the index does not round-trip");
}

}  // namespace kinedex::fuzz
