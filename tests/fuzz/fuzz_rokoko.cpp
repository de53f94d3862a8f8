// Rokoko Studio's JSON v3 datagrams, any bytes: the input is datagrams each after its
// 2-byte big-endian length (what is left at the end is one more), so that mutations reach
// the following of an actor across datagrams. Each datagram is read or refused with an
// offset inside it (or at its end); a pose delivered is the followed actor's, with unit
// rotations, bounded positions and every joint the standard joints need; never a crash,
// a hang or unbounded memory (the nesting is bounded).
#include <cmath>
#include <cstring>

#include "kinedex/drivers/rokoko_decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

struct Check final : kinedex::drivers::RokokoDecoder::Listener {
    const kinedex::drivers::RokokoDecoder* decoder = nullptr;
    const char* also = nullptr;  // the name this listener's actor is also followed by, or null
    void pose(const kinedex::drivers::RokokoPose& p) override {
        if (std::strcmp(p.name.data(), also != nullptr ? also : decoder->actor()) != 0)
            kinedex::fuzz::property_failed("a pose of an actor not followed");
        for (int b = 0; b < kinedex::kHumanoidBoneCount; ++b) {
            if (kinedex::kHumanoidBones[b].required && !p.present[b])
                kinedex::fuzz::property_failed("a pose lacking a required joint");
            if (!p.present[b]) continue;
            const auto& q = p.bones[b].q;
            const float n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
            if (!(std::fabs(n - 1) < 1e-3f)) kinedex::fuzz::property_failed("a rotation that is not a unit quaternion");
            for (float v : p.bones[b].p)
                if (!(std::fabs(v) <= kinedex::drivers::RokokoLimits::kMaxPosition))
                    kinedex::fuzz::property_failed("a position out of bounds");
        }
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Check check, other;
    kinedex::drivers::RokokoDecoder decoder(check, size > 0 && (data[0] & 1) ? "Performer" : "");
    check.decoder = other.decoder = &decoder;
    if (size > 0 && (data[0] & 2)) {
        other.also = "Ann";  // the second actor of the seeds (tests/fuzz/seeds/rokoko/two_actors.bin)
        decoder.also_follow(other, other.also);
    }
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
        kinedex::fuzz::check_fault(decoder.feed({data + at, length}), length, "a fault offset past the datagram");
        at += length;
        if (length == 0 && at < size) ++at;  // an empty datagram moves on
    }
    return 0;
}
