// What a network source tells as it happens, decided in one place: a silence (no frame for
// a second) and its end, and new faults, other senders and clock jumps each at most once a
// second (a flood of any of them makes one event a second, with the counts so far).
#pragma once
#include <cstdint>

namespace kinedex::drivers {

// True when a count grew since it was last reported, at most once per kIntervalNs.
class CountReport {
public:
    static constexpr std::int64_t kIntervalNs = 1'000'000'000;
    bool due(std::int64_t count, std::int64_t now_ns) {
        if (count <= reported_ || (last_ns_ != 0 && now_ns - last_ns_ <= kIntervalNs)) return false;
        reported_ = count;
        last_ns_ = now_ns;
        return true;
    }

private:
    std::int64_t reported_ = 0, last_ns_ = 0;
};

class SourceWatch {
public:
    static constexpr std::int64_t kSilenceNs = 1'000'000'000;
    // A frame came: the length of the silence it ends (seconds), 0 when there was none.
    double frame(std::int64_t now_ns) {
        const double gap = silent_ ? static_cast<double>(now_ns - last_frame_ns_) * 1e-9 : 0.0;
        silent_ = false;
        last_frame_ns_ = now_ns;
        return gap;
    }
    // True once, when a silence begins.
    bool silence_begins(std::int64_t now_ns) {
        if (silent_ || last_frame_ns_ == 0 || now_ns - last_frame_ns_ <= kSilenceNs) return false;
        silent_ = true;
        return true;
    }
    bool faults_to_report(std::int64_t faults, std::int64_t now_ns) { return faults_.due(faults, now_ns); }
    bool others_to_report(std::int64_t datagrams, std::int64_t now_ns) { return others_.due(datagrams, now_ns); }
    bool jumps_to_report(std::int64_t jumps, std::int64_t now_ns) { return jumps_.due(jumps, now_ns); }

private:
    std::int64_t last_frame_ns_ = 0;
    bool silent_ = false;
    CountReport faults_, others_, jumps_;
};

}  // namespace kinedex::drivers
