// A network source's refused datagrams by what was wrong with them (a Fault's reason and
// field), so that the malformed reports name the most frequent reason with its count, not
// only counts by kind (issue 34: "say within a second what is wrong"). Counting allocates
// nothing: a fault's texts are string literals, kept as pointers in fixed room.
#pragma once
#include <array>
#include <cstdint>
#include <cstring>

#include "kinedex/core/runtime/fault.hpp"

namespace kinedex::drivers {

class FaultTally {
public:
    // Distinct (reason, field) pairs kept; past them a fault counts only in total().
    static constexpr int kKept = 16;

    struct Entry {
        const char* reason = "";
        const char* field = "";
        const char* part = "";   // the last fault's of this pair
        std::size_t offset = 0;  // likewise
        std::int64_t count = 0;
    };

    // One refused datagram (source thread, no allocation). f must be a fault.
    void add(const Fault& f) {
        ++total_;
        for (int k = 0; k < kept_; ++k) {
            Entry& e = entries_[static_cast<std::size_t>(k)];
            if (std::strcmp(e.reason, f.reason()) == 0 && std::strcmp(e.field, f.field()) == 0) {
                ++e.count;
                e.part = f.part();
                e.offset = f.offset();
                return;
            }
        }
        if (kept_ < kKept)
            entries_[static_cast<std::size_t>(kept_++)] = {f.reason(), f.field(), f.part(), f.offset(), 1};
    }
    std::int64_t total() const { return total_; }
    // The most frequent pair (the first counted of equals); count 0 when none came.
    Entry most_frequent() const {
        Entry top;
        for (int k = 0; k < kept_; ++k)
            if (entries_[static_cast<std::size_t>(k)].count > top.count) top = entries_[static_cast<std::size_t>(k)];
        return top;
    }

private:
    std::array<Entry, kKept> entries_{};
    int kept_ = 0;
    std::int64_t total_ = 0;
};

}  // namespace kinedex::drivers
