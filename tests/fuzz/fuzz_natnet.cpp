// NatNet packets, any bytes: the first byte picks the stream's version (3.0, 3.1, 4.0, 4.1,
// 4.2), the rest is packets each after its 2-byte big-endian length (what is left at the
// end is one more). Each is read as server info and as model descriptions (a skeleton found
// there is then followed), and fed to a frame decoder following a fixed skeleton of three
// bones. Each is also read in place, as a skeleton first described once the stream runs
// is (read_natnet_model: every name a view inside the packet), and the first skeleton so
// read is followed by a decoder made with a late skeleton's room (follow(), as NatNet's
// spare follower does). Every refusal names an offset inside its packet; a frame delivered has unit
// rotations, bounded positions and the followed skeleton's bone count; numbered by its time
// stamp it never fills more lost frames than the time that passed and the clock's bound;
// never a crash.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string_view>
#include <vector>

#include "kinedex/drivers/frame_clock.hpp"
#include "kinedex/drivers/natnet_decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

namespace d = kinedex::drivers;
constexpr double kFps = 120;
constexpr std::int64_t kPacketNs = 1'000'000;

struct Check final : d::NatNetFrameDecoder::Listener {
    int bones = 0;
    d::FrameClock clock{kFps};
    std::int64_t arrival_ns = 0, last = -1;
    void frame(const d::NatNetFrame& f) override {
        if (f.bone_count != bones) kinedex::fuzz::property_failed("a frame of another bone count than followed");
        for (int b = 0; b < f.bone_count; ++b) {
            const auto& q = f.bones[static_cast<std::size_t>(b)].q;
            if (!(std::fabs(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1) < 2e-2f))
                kinedex::fuzz::property_failed("a rotation that is not a unit quaternion");
            for (float v : f.bones[static_cast<std::size_t>(b)].p)
                if (!(std::fabs(v) <= d::NatNetLimits::kMaxPosition))
                    kinedex::fuzz::property_failed("a position out of bounds");
        }
        const std::int64_t n = clock.number(arrival_ns, f.timestamp);
        if (n >= 0 && n <= last) kinedex::fuzz::property_failed("a frame number that does not increase");
        if (n >= 0) last = n;
        const double budget = (static_cast<double>(arrival_ns) * 1e-9 + d::FrameClock::kMaxJumpS) * kFps;
        if (static_cast<double>(clock.lost()) > budget + 1)
            kinedex::fuzz::property_failed("more frames lost than time passed");
    }
};

// The late path: the skeletons of a packet read in place, the first one followed by
// `late` from then on (its bones copied into room reserved once).
struct LateReader final : d::NatNetModelReader {
    std::span<const std::uint8_t> packet;
    d::NatNetFrameDecoder* late = nullptr;
    Check* late_check = nullptr;
    std::vector<d::NatNetBoneDescription> bones;
    bool followed = false;
    void skeleton(const d::NatNetSkeletonView& s) override {
        if (s.bone_count < 0 || s.bone_count > d::kNatNetMaxBones)
            kinedex::fuzz::property_failed("a skeleton read in place of a bone count out of the limit");
        within_packet(s.name);
        for (int b = 0; b < s.bone_count; ++b) within_packet(s.bones[static_cast<std::size_t>(b)].name);
        if (followed || s.bone_count == 0) return;
        bones.resize(static_cast<std::size_t>(s.bone_count));
        int top = 0;
        for (int b = 0; b < s.bone_count; ++b) {
            const d::NatNetBoneView& v = s.bones[static_cast<std::size_t>(b)];
            bones[static_cast<std::size_t>(b)] = {{}, v.id, v.parent, v.offset};
            top = std::max(top, v.id & 0xffff);
        }
        const bool fits = top <= d::kNatNetMaxLateBoneId;
        if (late->follow(s.id, bones) != fits)
            kinedex::fuzz::property_failed("follow() refused a skeleton within its room, or took one beyond it");
        if (fits) {
            followed = true;
            late_check->bones = s.bone_count;
        }
    }
    void within_packet(std::string_view name) const {
        const auto* begin = reinterpret_cast<const char*>(packet.data());
        if (name.empty()) return;
        if (name.data() < begin || name.data() + name.size() > begin + packet.size())
            kinedex::fuzz::property_failed("a name read in place that is not inside the packet");
    }
};

d::NatNetSkeletonDescription three_bones() {
    d::NatNetSkeletonDescription s;
    s.name = "Skeleton";
    s.id = 1;
    s.bones = {{"Skeleton_Hip", 1, 0, {0, 0, 0}},
               {"Skeleton_Ab", 2, 1, {0, 0.1f, 0}},
               {"Skeleton_LThigh", 3, 1, {0.1f, 0, 0}}};
    return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    constexpr d::NatNetVersion kVersions[] = {{3, 0}, {3, 1}, {4, 0}, {4, 1}, {4, 2}};
    const d::NatNetVersion version = kVersions[data[0] % 5];
    Check check;
    check.bones = 3;
    auto decoder = std::make_unique<d::NatNetFrameDecoder>(check, version, three_bones());
    std::unique_ptr<d::NatNetFrameDecoder> described;  // following a skeleton the input described
    Check described_check;
    Check late_check;
    late_check.bones = 3;
    d::NatNetFrameDecoder late(late_check, version, three_bones(), d::kNatNetMaxLateBoneId + 1);
    auto scratch = std::make_unique<d::NatNetSkeletonView>();
    LateReader reader;
    reader.late = &late;
    reader.late_check = &late_check;
    reader.bones.reserve(d::kNatNetMaxBones);
    std::size_t at = 1;
    while (at < size) {
        std::size_t length = size - at;
        if (length >= 2) {
            const std::size_t said = (std::size_t{data[at]} << 8) | data[at + 1];
            if (said <= length - 2) {
                at += 2;
                length = said;
            }
        }
        const std::span<const std::uint8_t> packet(data + at, length);
        d::NatNetServerInfo info;
        kinedex::fuzz::check_fault(d::parse_natnet_server_info(packet, info), length,
                                   "a server info fault offset past the packet");
        d::NatNetModel model;
        if (const kinedex::Fault f = d::parse_natnet_model(packet, version, model)) {
            kinedex::fuzz::check_fault(f, length, "a model fault offset past the packet");
        } else if (!described && !model.skeletons.empty()) {
            if (model.skeletons[0].bones.size() > static_cast<std::size_t>(d::kNatNetMaxBones))
                kinedex::fuzz::property_failed("a skeleton of more bones than the limit");
            described_check.bones = static_cast<int>(model.skeletons[0].bones.size());
            described = std::make_unique<d::NatNetFrameDecoder>(described_check, version, model.skeletons[0]);
        }
        reader.packet = packet;
        kinedex::fuzz::check_fault(d::read_natnet_model(packet, version, *scratch, reader), length,
                                   "a model fault offset past the packet (read in place)");
        check.arrival_ns += kPacketNs;
        described_check.arrival_ns = late_check.arrival_ns = check.arrival_ns;
        kinedex::fuzz::check_fault(decoder->feed(packet), length, "a frame fault offset past the packet");
        if (described)
            kinedex::fuzz::check_fault(described->feed(packet), length, "a frame fault offset past the packet");
        kinedex::fuzz::check_fault(late.feed(packet), length, "a frame fault offset past the packet (late)");
        at += length;
        if (length == 0 && at < size) ++at;
    }
    return 0;
}
