// The pipeline's clock: steady, in nanoseconds (arrival stamps and latencies).
#pragma once
#include <chrono>
#include <cstdint>

namespace kinedex::stream {

inline std::int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

}  // namespace kinedex::stream
