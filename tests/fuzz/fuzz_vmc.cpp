// A VMC datagram, any bytes: read whole or refused with an offset inside it; a frame it
// completes has unit rotations and bounded positions; never a crash.
#include <cmath>

#include "kinedex/drivers/vmc_decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

struct Check final : kinedex::drivers::VmcDecoder::Listener {
    void frame(const kinedex::drivers::VmcFrame& f) override {
        for (int b = 0; b < kinedex::kHumanoidBoneCount; ++b) {
            if (!f.present[b]) continue;
            const auto& q = f.bones[b].q;
            const float n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
            if (!(std::fabs(n - 1) < 1e-3f)) kinedex::fuzz::property_failed("a rotation that is not a unit quaternion");
            for (float v : f.bones[b].p)
                if (!(std::fabs(v) <= 1e4f)) kinedex::fuzz::property_failed("a position out of bounds");
        }
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Check check;
    kinedex::drivers::VmcDecoder decoder(check);
    std::size_t offset = 0;
    // Twice: the second datagram meets the state the first left.
    for (int i = 0; i < 2; ++i)
        if (!decoder.feed({data, size}, offset) && offset > size)
            kinedex::fuzz::property_failed("a fault offset past the datagram");
    return 0;
}
