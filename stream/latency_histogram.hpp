// Latencies in microseconds, counted into fixed bins: recording never allocates.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>

namespace kinedex::stream {

class LatencyHistogram {
public:
    void add(double us) {
        const auto bin = static_cast<std::size_t>(std::clamp(us * 4.0, 0.0, static_cast<double>(kBins - 1)));
        ++bins_[bin];
        ++count_;
        max_ = std::max(max_, us);
    }
    // The q-quantile (0..1), to a quarter microsecond.
    double quantile(double q) const {
        if (count_ == 0) return 0;
        const auto want = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
        std::uint64_t seen = 0;
        for (std::size_t b = 0; b < kBins; ++b)
            if ((seen += bins_[b]) >= want) return std::min(max_, (static_cast<double>(b) + 1) / 4.0);
        return max_;
    }
    double max() const { return max_; }

private:
    static constexpr std::size_t kBins = 4 * 20000;  // up to 20 ms in quarter microseconds
    std::array<std::uint32_t, kBins> bins_{};
    std::uint64_t count_ = 0;
    double max_ = 0;
};

}  // namespace kinedex::stream
