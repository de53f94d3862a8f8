// A VMC datagram, any bytes: read whole or refused with an offset inside it; a frame it
// completes has unit rotations and bounded positions, and numbered by its sender's clock
// (one frame a millisecond) never fills more lost frames than the time that passed and
// the clock's bound (FrameClock::kMaxJumpS); never a crash.
#include <cmath>

#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/vmc_decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

constexpr double kFps = 120;
constexpr std::int64_t kFrameNs = 1'000'000;

struct Check final : kinedex::drivers::VmcDecoder::Listener {
    kinedex::drivers::FrameClock clock{kFps};
    std::int64_t frames = 0, last = -1;
    void frame(const kinedex::drivers::VmcFrame& f) override {
        for (int b = 0; b < kinedex::kHumanoidBoneCount; ++b) {
            if (!f.present[b]) continue;
            const auto& q = f.bones[b].q;
            const float n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
            if (!(std::fabs(n - 1) < 1e-3f)) kinedex::fuzz::property_failed("a rotation that is not a unit quaternion");
            for (float v : f.bones[b].p)
                if (!(std::fabs(v) <= 1e4f)) kinedex::fuzz::property_failed("a position out of bounds");
        }
        const std::int64_t n = clock.number(frames++ * kFrameNs, f.has_time ? f.sender_time : std::nan(""));
        if (n >= 0 && n <= last) kinedex::fuzz::property_failed("a frame number that does not increase");
        if (n >= 0) last = n;
        const double budget =
            (static_cast<double>(frames) * kFrameNs * 1e-9 + kinedex::drivers::FrameClock::kMaxJumpS) * kFps;
        if (static_cast<double>(clock.lost()) > budget + 1)
            kinedex::fuzz::property_failed("more frames lost than time passed");
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Check check;
    kinedex::drivers::VmcDecoder decoder(check);
    // Three times: the second datagram meets the state the first left; the third a new
    // sender's (a half frame dropped).
    for (int i = 0; i < 3; ++i) {
        if (i == 2) {
            decoder.restart();
            check.clock.restart();
        }
        kinedex::fuzz::check_fault(decoder.feed({data, size}), size, "a fault offset past the datagram");
    }
    return 0;
}
