// What a source most often refused input for (a decoder's Fault), for the run's summary
// (Source::most_frequent_fault, Summary::source_fault).
#pragma once
#include <cstdint>
#include <string>

namespace kinedex::stream {

struct SourceFault {
    std::string reason;      // "truncated"; empty when nothing was refused
    std::string where;       // the field and part, and the last such fault's byte offset
    std::int64_t count = 0;  // of that reason
    std::int64_t of = 0;     // refused in all
};

}  // namespace kinedex::stream
