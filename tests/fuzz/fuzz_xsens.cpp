// Xsens MVN datagrams, any bytes: the input is datagrams each after its 2-byte big-endian
// length (what is left at the end is one more), so that mutations reach the assembly of a
// pose split over datagrams and of several characters. Each datagram is read or refused
// with an offset inside it; a pose delivered has unit rotations, bounded positions and the
// followed character; numbered by its time code it never fills more lost frames than the
// time that passed and the clock's bound (FrameClock::kMaxJumpS); never a crash.
#include <cmath>

#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/xsens_decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

constexpr double kFps = 120;
constexpr std::int64_t kDatagramNs = 1'000'000;

struct Check final : kinedex::drivers::XsensDecoder::Listener {
    const kinedex::drivers::XsensDecoder* decoder = nullptr;
    kinedex::drivers::FrameClock clock{kFps};
    std::int64_t arrival_ns = 0, last = -1;
    void pose(const kinedex::drivers::MvnPose& p) override {
        if (p.character != decoder->character()) kinedex::fuzz::property_failed("a pose of a character not followed");
        for (const auto& s : p.segments) {
            const float n = s.q[0] * s.q[0] + s.q[1] * s.q[1] + s.q[2] * s.q[2] + s.q[3] * s.q[3];
            if (!(std::fabs(n - 1) < 1e-3f)) kinedex::fuzz::property_failed("a rotation that is not a unit quaternion");
            for (float v : s.p)
                if (!(std::fabs(v) <= kinedex::drivers::XsensLimits::kMaxPosition))
                    kinedex::fuzz::property_failed("a position out of bounds");
        }
        const std::int64_t n = clock.number(arrival_ns, static_cast<double>(p.time_ms) * 1e-3);
        if (n >= 0 && n <= last) kinedex::fuzz::property_failed("a frame number that does not increase");
        if (n >= 0) last = n;
        const double budget = (static_cast<double>(arrival_ns) * 1e-9 + kinedex::drivers::FrameClock::kMaxJumpS) * kFps;
        if (static_cast<double>(clock.lost()) > budget + 1)
            kinedex::fuzz::property_failed("more frames lost than time passed");
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Check check;
    kinedex::drivers::XsensDecoder decoder(check);
    check.decoder = &decoder;
    std::size_t at = 0;
    while (at < size) {
        std::size_t length = size - at;
        if (length >= 2) {
            const std::size_t said = (std::size_t{data[at]} << 8) | data[at + 1];
            if (said <= length - 2) {
                at += 2;
                length = said;
            }
        }
        check.arrival_ns += kDatagramNs;
        kinedex::fuzz::check_fault(decoder.feed({data + at, length}), length, "a fault offset past the datagram");
        at += length;
        if (length == 0 && at < size) ++at;  // an empty datagram moves on
    }
    return 0;
}
