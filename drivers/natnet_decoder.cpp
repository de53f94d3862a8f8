#include "kinedex/drivers/natnet_decoder.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <memory>

namespace kinedex::drivers {
namespace {

// A little-endian reader over one packet that never reads past its end: a read that does
// not fit marks the reader short, with the offset it stopped at.
struct PacketReader {
    std::span<const std::uint8_t> d;
    std::size_t at = 0;
    bool shorter = false;  // a read went past the end
    bool bad = false;      // a count or a string out of range
    std::size_t fault_at = 0;

    bool ok() const { return !shorter && !bad; }
    // The fault that stopped the reader (it must have stopped: !ok()).
    Fault fault() const {
        assert(!ok());
        return {fault_at, shorter ? "truncated" : "a count or size out of range"};
    }
    bool has(std::size_t n) {
        if (shorter || bad) return false;
        if (d.size() - at < n) {
            shorter = true;
            fault_at = d.size();
            return false;
        }
        return true;
    }
    void skip(std::size_t n) {
        if (has(n)) at += n;
    }
    std::int32_t i32() {
        if (!has(4)) return 0;
        const std::uint32_t v = std::uint32_t{d[at]} | (std::uint32_t{d[at + 1]} << 8) |
                                (std::uint32_t{d[at + 2]} << 16) | (std::uint32_t{d[at + 3]} << 24);
        at += 4;
        return static_cast<std::int32_t>(v);
    }
    float f32() {
        const std::int32_t bits = i32();
        float f = 0;
        std::memcpy(&f, &bits, 4);
        return f;
    }
    double f64() {
        if (!has(8)) return 0;
        double v = 0;
        std::memcpy(&v, d.data() + at, 8);  // the x86 and ARM servers Motive runs on are little-endian
        at += 8;
        return v;
    }
    // A count that must lie in [0, max].
    std::int32_t count(std::int32_t max) {
        const std::size_t from = at;
        const std::int32_t n = i32();
        if (ok() && (n < 0 || n > max)) {
            bad = true;
            fault_at = from;
        }
        return ok() ? n : 0;
    }
    // A NUL-terminated string (the NUL read past).
    std::string_view text() {
        if (shorter || bad) return {};
        const void* end = std::memchr(d.data() + at, 0, d.size() - at);
        if (!end) {
            shorter = true;
            fault_at = d.size();
            return {};
        }
        const auto n = static_cast<std::size_t>(static_cast<const std::uint8_t*>(end) - (d.data() + at));
        const std::string_view s(reinterpret_cast<const char*>(d.data() + at), n);
        at += n + 1;
        return s;
    }
    // The 4.1+ byte count of the section that follows (none before 4.1).
    std::int32_t section_bytes(NatNetVersion v) {
        if (!v.at_least(4, 1)) return -1;
        const std::size_t from = at;
        const std::int32_t n = i32();
        if (ok() && n < 0) {
            bad = true;
            fault_at = from;
        }
        return n;
    }
};

bool rotation_ok(const std::array<float, 4>& q) {
    const float n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    return std::fabs(n - 1) <= NatNetLimits::kUnitTolerance;
}

// A rigid body's description (a skeleton's bone is one): name, id, parent, offset,
// rotation offset (4.2+), markers (3.0+; their names 4.0+).
NatNetBoneView read_rigid_body_description(PacketReader& r, NatNetVersion v) {
    NatNetBoneView b;
    b.name = r.text();
    b.id = r.i32();
    b.parent = r.i32();
    for (float& c : b.offset) c = r.f32();
    if (v.at_least(4, 2)) r.skip(16);
    const std::int32_t markers = r.count(NatNetLimits::kMaxCount);
    r.skip(static_cast<std::size_t>(markers) * 16);
    if (v.at_least(4, 0))
        for (std::int32_t m = 0; m < markers && r.ok(); ++m) r.text();
    return b;
}

void read_names(PacketReader& r, std::int32_t n) {
    for (std::int32_t i = 0; i < n && r.ok(); ++i) r.text();
}

}  // namespace

Fault natnet_header(std::span<const std::uint8_t> packet, NatNetMessage& id) {
    if (packet.size() < kNatNetHeaderBytes) return {packet.size(), "shorter than its header"};
    id = static_cast<NatNetMessage>(packet[0] | (packet[1] << 8));
    const std::size_t payload = packet[2] | (packet[3] << 8);
    if (kNatNetHeaderBytes + payload > packet.size()) return {2, "shorter than its payload size says"};
    if (kNatNetHeaderBytes + payload < packet.size()) return {2, "longer than its payload size says"};
    return {};
}

Fault parse_natnet_server_info(std::span<const std::uint8_t> packet, NatNetServerInfo& out) {
    NatNetMessage id{};
    if (const Fault f = natnet_header(packet, id)) return f;
    if (id != NatNetMessage::server_info) return {0, "not NAT_SERVERINFO"};
    PacketReader r{packet, kNatNetHeaderBytes};
    if (!r.has(kNatNetNameBytes + 8)) return r.fault();
    const auto* name = reinterpret_cast<const char*>(packet.data() + r.at);
    out.application.assign(name, strnlen(name, kNatNetNameBytes));
    r.at += kNatNetNameBytes;
    for (int& v : out.application_version) v = packet[r.at++];
    out.natnet.major = packet[r.at];
    out.natnet.minor = packet[r.at + 1];
    if (out.natnet.major < 3) return {r.at, "NatNet before 3.0"};  // 2.x streams are not read
    return {};
}

namespace {

// NAT_MODELDEF's descriptions in the stream's version: each skeleton handed to `reader` in
// `scratch`; the others counted in `out` (its skeletons untouched).
Fault walk_natnet_model(std::span<const std::uint8_t> packet, NatNetVersion v, NatNetSkeletonView& scratch,
                        NatNetModelReader& reader, NatNetModel& out) {
    NatNetMessage id{};
    if (const Fault f = natnet_header(packet, id)) return f;
    if (id != NatNetMessage::model_def) return {0, "not NAT_MODELDEF"};
    PacketReader r{packet, kNatNetHeaderBytes};
    const std::int32_t datasets = r.count(NatNetLimits::kMaxCount);
    for (std::int32_t i = 0; i < datasets && r.ok(); ++i) {
        const std::size_t type_at = r.at;
        const std::int32_t type = r.i32();
        const std::int32_t size = r.section_bytes(v);
        const std::size_t begin = r.at;
        switch (type) {
            case 0:  // marker set: name, marker names
                r.text();
                read_names(r, r.count(NatNetLimits::kMaxCount));
                ++out.marker_sets;
                break;
            case 1:
                read_rigid_body_description(r, v);
                ++out.rigid_bodies;
                break;
            case 2: {
                scratch.name = r.text();
                scratch.id = r.i32();
                scratch.bone_count = r.count(kNatNetMaxBones);
                for (std::int32_t b = 0; b < scratch.bone_count && r.ok(); ++b)
                    scratch.bones[static_cast<std::size_t>(b)] = read_rigid_body_description(r, v);
                if (r.ok() && (size < 0 || r.at - begin == static_cast<std::size_t>(size))) reader.skeleton(scratch);
                break;
            }
            case 3:  // force plate: id, serial, size, origin, calibration matrix, corners, types, channel names
                r.i32();
                r.text();
                r.skip(4 * (2 + 3 + 144 + 12 + 2));
                read_names(r, r.count(NatNetLimits::kMaxCount));
                ++out.others;
                break;
            case 4:  // device: id, name, serial, types, channel names
                r.i32();
                r.text();
                r.text();
                r.skip(8);
                read_names(r, r.count(NatNetLimits::kMaxCount));
                ++out.others;
                break;
            case 5:  // camera: name, position, orientation
                r.text();
                r.skip(28);
                ++out.others;
                break;
            default:  // an asset (4.1+) or a type this reader does not know: its size says how far
                if (size < 0) return {type_at, "a description of an unknown type without its size"};
                r.skip(static_cast<std::size_t>(size));
                ++out.others;
                break;
        }
        if (!r.ok()) break;
        if (size >= 0 && r.at - begin != static_cast<std::size_t>(size))
            return {begin - 4, "a description's size disagrees with its contents"};
    }
    if (!r.ok()) return r.fault();
    if (r.at != packet.size()) return {r.at, "bytes past the descriptions"};
    return {};
}

// The skeletons read, owned (set-up: allocates).
struct OwnedSkeletons final : NatNetModelReader {
    std::vector<NatNetSkeletonDescription>& out;
    explicit OwnedSkeletons(std::vector<NatNetSkeletonDescription>& to) : out(to) {}
    void skeleton(const NatNetSkeletonView& s) override { out.push_back(owned_description(s)); }
};

}  // namespace

NatNetSkeletonDescription owned_description(const NatNetSkeletonView& s) {
    NatNetSkeletonDescription d;
    d.name = s.name;
    d.id = s.id;
    for (int b = 0; b < s.bone_count; ++b) {
        const NatNetBoneView& v = s.bones[static_cast<std::size_t>(b)];
        d.bones.push_back({std::string(v.name), v.id, v.parent, v.offset});
    }
    return d;
}

Fault parse_natnet_model(std::span<const std::uint8_t> packet, NatNetVersion v, NatNetModel& out) {
    out = {};
    auto scratch = std::make_unique<NatNetSkeletonView>();
    OwnedSkeletons owned(out.skeletons);
    return walk_natnet_model(packet, v, *scratch, owned, out);
}

Fault read_natnet_model(std::span<const std::uint8_t> packet, NatNetVersion v, NatNetSkeletonView& scratch,
                        NatNetModelReader& reader) {
    NatNetModel counts;
    return walk_natnet_model(packet, v, scratch, reader, counts);
}

NatNetFrameDecoder::NatNetFrameDecoder(Listener& listener, NatNetVersion version,
                                       const NatNetSkeletonDescription& skeleton, std::size_t id_room)
    : listener_(listener), version_(version) {
    int top = 0;
    for (const auto& b : skeleton.bones) top = std::max(top, b.id & 0xffff);
    slot_of_bone_.reserve(std::max(id_room, static_cast<std::size_t>(top) + 1));
    const bool followed = follow(skeleton.id, skeleton.bones);
    assert(followed);
    (void)followed;
}

bool NatNetFrameDecoder::follow(int skeleton_id, std::span<const NatNetBoneDescription> bones) {
    if (bones.size() > static_cast<std::size_t>(kNatNetMaxBones)) return false;
    int top = 0;
    for (const auto& b : bones) top = std::max(top, b.id & 0xffff);
    if (static_cast<std::size_t>(top) + 1 > slot_of_bone_.capacity()) return false;
    slot_of_bone_.assign(static_cast<std::size_t>(top) + 1, -1);  // within its room: no allocation
    for (std::size_t i = 0; i < bones.size(); ++i)
        slot_of_bone_[static_cast<std::size_t>(bones[i].id & 0xffff)] = static_cast<std::int16_t>(i);
    skeleton_id_ = skeleton_id;
    bone_count_ = static_cast<int>(bones.size());
    frame_.bone_count = bone_count_;
    delivered_any_ = false;
    return true;
}

Fault NatNetFrameDecoder::fault(std::int64_t& counter, const Fault& f) {
    ++counter;
    return f;
}

bool NatNetFrameDecoder::is_late(std::int32_t frame_number, double timestamp) {
    if (!delivered_any_) return false;
    const auto since =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(frame_number) - static_cast<std::uint32_t>(last_frame_));
    if (since > 0) return false;
    if (since < -kMaxLateFrames || timestamp < last_timestamp_ - FrameClock::kMaxJumpS) {
        ++counters_.sender_restarts;
        return false;
    }
    ++counters_.late;  // reordered (or repeated: since == 0)
    return true;
}

Fault NatNetFrameDecoder::feed(std::span<const std::uint8_t> packet) {
    ++counters_.packets;
    NatNetMessage id{};
    if (packet.size() < kNatNetHeaderBytes)
        return fault(counters_.truncated, {packet.size(), "shorter than its header"});
    if (const Fault f = natnet_header(packet, id)) {
        const std::size_t payload = packet[2] | (packet[3] << 8);
        return fault(kNatNetHeaderBytes + payload > packet.size() ? counters_.truncated : counters_.wrong_sizes, f);
    }
    if (id != NatNetMessage::frame_of_data) {
        ++counters_.other_messages;
        return {};
    }
    const NatNetVersion v = version_;
    PacketReader r{packet, kNatNetHeaderBytes};
    auto failed = [&]() { return fault(r.shorter ? counters_.truncated : counters_.bad_values, r.fault()); };
    // Skips a section of `count` items by its 4.1+ byte count, or item by item with `walk`.
    auto section = [&](auto&& walk) {
        const std::int32_t n = r.count(kMaxCount);
        const std::int32_t size = r.section_bytes(v);
        const std::size_t begin = r.at;
        if (size >= 0) {
            r.skip(static_cast<std::size_t>(size));
        } else {
            for (std::int32_t i = 0; i < n && r.ok(); ++i) walk();
        }
        return begin;
    };
    const std::int32_t frame_number = r.i32();
    section([&] {  // marker sets: name, markers
        r.text();
        r.skip(static_cast<std::size_t>(r.count(kMaxCount)) * 12);
    });
    section([&] { r.skip(12); });                     // unlabeled ("other") markers
    section([&] { r.skip(kNatNetRigidBodyBytes); });  // rigid bodies
    if (!r.ok()) return failed();

    // Skeletons: the followed one's bones taken, checked before the frame is delivered.
    bool found = false, model_ok = true;
    std::size_t bad_at = 0;
    std::array<std::int32_t, kMaxSkeletons> others{};  // the other skeletons' ids, for the listener
    int other_count = 0;
    const std::int32_t skeletons = r.count(kMaxSkeletons);
    const std::int32_t skeletons_size = r.section_bytes(v);
    const std::size_t skeletons_begin = r.at;
    for (std::int32_t s = 0; s < skeletons && r.ok(); ++s) {
        const std::int32_t sid = r.i32();
        const std::int32_t bones = r.count(kNatNetMaxBones);
        if (!r.ok()) break;
        const std::size_t bones_at = r.at;
        r.skip(static_cast<std::size_t>(bones) * kNatNetRigidBodyBytes);
        if (!r.ok()) continue;
        if (sid != skeleton_id_) {
            others[static_cast<std::size_t>(other_count++)] = sid;
            continue;
        }
        found = true;
        if (bones != bone_count_) {
            model_ok = false;
            bad_at = bones_at - 4;
            continue;
        }
        std::uint64_t seen[(kNatNetMaxBones + 63) / 64] = {};
        for (std::int32_t b = 0; b < bones; ++b) {
            const std::uint8_t* p = packet.data() + bones_at + static_cast<std::size_t>(b) * kNatNetRigidBodyBytes;
            PacketReader br{packet, static_cast<std::size_t>(p - packet.data())};
            const std::int32_t bid = br.i32();
            const int high = (bid >> 16) & 0xffff, low = bid & 0xffff;
            const int slot =
                (high == 0 || high == (skeleton_id_ & 0xffff)) && low < static_cast<int>(slot_of_bone_.size())
                    ? slot_of_bone_[static_cast<std::size_t>(low)]
                    : -1;
            if (slot < 0 || (seen[slot / 64] >> (slot % 64) & 1)) {
                model_ok = false;
                bad_at = static_cast<std::size_t>(p - packet.data());
                break;
            }
            seen[slot / 64] |= std::uint64_t{1} << (slot % 64);
            NatNetBonePose& out = frame_.bones[static_cast<std::size_t>(slot)];
            for (float& c : out.p) c = br.f32();
            for (float& c : out.q) c = br.f32();
            const std::size_t values_at = static_cast<std::size_t>(p - packet.data()) + 4;
            for (std::size_t k = 0; k < 7; ++k) {
                const float c = k < 3 ? out.p[k] : out.q[k - 3];
                if (!(std::fabs(c) <= kMaxPosition))
                    return fault(counters_.bad_values, {values_at + 4 * k, "a value not finite or huge"});
            }
            if (!rotation_ok(out.q))
                return fault(counters_.bad_values, {values_at + 12, "a rotation not a unit quaternion"});
        }
    }
    if (!r.ok()) return failed();
    if (skeletons_size >= 0 && r.at - skeletons_begin != static_cast<std::size_t>(skeletons_size))
        return fault(counters_.wrong_sizes, {skeletons_begin - 4, "the skeletons' size disagrees with them"});

    if (v.at_least(4, 1)) section([] {});  // assets (sized)
    section([&] { r.skip(26); });          // labeled markers: id, position, size, params, residual
    auto channels = [&] {                  // force plates and devices: id, channels of frames of floats
        r.i32();
        const std::int32_t n = r.count(kMaxCount);
        for (std::int32_t c = 0; c < n && r.ok(); ++c) r.skip(static_cast<std::size_t>(r.count(kMaxCount)) * 4);
    };
    section(channels);
    section(channels);
    r.skip(8);  // time code, subframe
    const std::size_t timestamp_at = r.at;
    const double timestamp = r.f64();
    r.skip(24);                       // camera mid-exposure, data received, transmit (high-resolution clock)
    if (v.at_least(4, 1)) r.skip(8);  // precision time stamp
    const std::size_t params_at = r.at;
    r.skip(2);  // frame parameters: 0x01 recording, 0x02 tracked models changed
    if (!r.ok()) return failed();
    const bool changed = (packet[params_at] & 0x02) != 0;
    // The SDK's client reads a 4-byte end-of-data tag after the parameters; a packet without
    // it is taken too.
    const std::size_t left = packet.size() - r.at;
    if (left != 0 && left != 4) return fault(counters_.wrong_sizes, {r.at, "bytes past the frame"});
    if (!std::isfinite(timestamp) || timestamp < 0)
        return fault(counters_.bad_values, {timestamp_at, "a time stamp not finite or negative"});

    if (found && !model_ok)
        return fault(counters_.wrong_model, {bad_at, "the skeleton's bones are not the description's"});
    if (!found)
        ++counters_.no_skeleton;
    else if (!is_late(frame_number, timestamp)) {
        frame_.frame_number = frame_number;
        frame_.timestamp = timestamp;
        delivered_any_ = true;
        last_frame_ = frame_number;
        last_timestamp_ = timestamp;
        ++counters_.frames;
        listener_.frame(frame_);
    }
    if (changed) {
        ++counters_.models_changed;
        listener_.models_changed();
    }
    for (int k = 0; k < other_count; ++k) listener_.other_skeleton(others[static_cast<std::size_t>(k)]);
    return {};
}

}  // namespace kinedex::drivers
