// Rokoko Studio's JSON v3 datagrams, any bytes: the input is datagrams each after its
// 2-byte big-endian length (what is left at the end is one more), so that mutations reach
// the following of an actor across datagrams. Each datagram is read or refused with an
// offset inside it (or at its end); a pose delivered is the followed actor's, with unit
// rotations, bounded positions and every joint the standard joints need; never a crash,
// a hang or unbounded memory (the nesting is bounded). A second decoder reads every datagram
// with its general reader alone (simdjson's): the decoder as made, its fast reader first,
// gives the same fault, counters and poses, bit for bit.
#include <cmath>
#include <cstring>

#include "kinedex/drivers/rokoko_decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

struct Check final : kinedex::drivers::RokokoDecoder::Listener {
    const kinedex::drivers::RokokoDecoder* decoder = nullptr;
    const char* also = nullptr;  // the name this listener's actor is also followed by, or null
    int poses = 0;
    kinedex::drivers::RokokoPose last;
    void pose(const kinedex::drivers::RokokoPose& p) override {
        ++poses;
        last = p;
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

bool same_pose(const Check& a, const Check& b) {
    if (a.poses != b.poses) return false;
    if (a.poses == 0) return true;
    const kinedex::drivers::RokokoPose &p = a.last, &q = b.last;
    return std::strcmp(p.name.data(), q.name.data()) == 0 && std::memcmp(&p.timestamp, &q.timestamp, 8) == 0 &&
           std::memcmp(&p.fps, &q.fps, 8) == 0 && p.packet == q.packet && p.present == q.present &&
           std::memcmp(&p.bones, &q.bones, sizeof p.bones) == 0;
}
bool same_counters(const kinedex::drivers::RokokoCounters& a, const kinedex::drivers::RokokoCounters& b) {
    return a.datagrams == b.datagrams && a.frames == b.frames && a.oversized == b.oversized &&
           a.compressed == b.compressed && a.not_json == b.not_json && a.truncated == b.truncated &&
           a.too_deep == b.too_deep && a.wrong_version == b.wrong_version && a.missing_fields == b.missing_fields &&
           a.missing_joints == b.missing_joints && a.bad_values == b.bad_values && a.without_actor == b.without_actor &&
           a.other_actors == b.other_actors;
}
bool same_fault(const kinedex::Fault& a, const kinedex::Fault& b) {
    return a.failed() == b.failed() && a.offset() == b.offset() && std::strcmp(a.reason(), b.reason()) == 0 &&
           std::strcmp(a.field(), b.field()) == 0 && std::strcmp(a.part(), b.part()) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Check check, other, general_check, general_other;
    const char* actor = size > 0 && (data[0] & 1) ? "Performer" : "";
    kinedex::drivers::RokokoDecoder decoder(check, actor), general(general_check, actor);
    general.read_generally_only(true);
    check.decoder = other.decoder = &decoder;
    general_check.decoder = general_other.decoder = &general;
    if (size > 0 && (data[0] & 2)) {
        other.also = general_other.also =
            "Ann";  // the second actor of the seeds (tests/fuzz/seeds/rokoko/two_actors.bin)
        decoder.also_follow(other, other.also);
        general.also_follow(general_other, general_other.also);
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
        const kinedex::Fault fault = decoder.feed({data + at, length});
        kinedex::fuzz::check_fault(fault, length, "a fault offset past the datagram");
        if (!same_fault(fault, general.feed({data + at, length})) ||
            !same_counters(decoder.counters(), general.counters()) || !same_pose(check, general_check) ||
            !same_pose(other, general_other) || std::strcmp(decoder.actor(), general.actor()) != 0)
            kinedex::fuzz::property_failed("the fast reader and the general reader disagree");
        at += length;
        if (length == 0 && at < size) ++at;  // an empty datagram moves on
    }
    return 0;
}
