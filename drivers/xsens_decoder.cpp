#include "kinedex/drivers/xsens_decoder.hpp"

#include <cassert>
#include <cmath>
#include <cstring>

#include "kinedex/drivers/detail/big_endian.hpp"

namespace kinedex::drivers {
namespace {

// The highest segment id a type-02 datagram carries: 23 body segments, 4 props, 40 finger
// segments (specification, 3.1).
constexpr std::int32_t kMaxSegmentId = kMvnSegmentCount + 4 + 40;

using detail::be32;
float be_float(const std::uint8_t* p) {
    const std::uint32_t bits = be32(p);
    float f = 0;
    std::memcpy(&f, &bits, 4);
    return f;
}
bool is_digit(std::uint8_t c) {
    return c >= '0' && c <= '9';
}

}  // namespace

const std::array<const char*, kMvnSegmentCount> kMvnSegmentNames = {"Pelvis",
                                                                    "L5",
                                                                    "L3",
                                                                    "T12",
                                                                    "T8",
                                                                    "Neck",
                                                                    "Head",
                                                                    "Right Shoulder",
                                                                    "Right Upper Arm",
                                                                    "Right Forearm",
                                                                    "Right Hand",
                                                                    "Left Shoulder",
                                                                    "Left Upper Arm",
                                                                    "Left Forearm",
                                                                    "Left Hand",
                                                                    "Right Upper Leg",
                                                                    "Right Lower Leg",
                                                                    "Right Foot",
                                                                    "Right Toe",
                                                                    "Left Upper Leg",
                                                                    "Left Lower Leg",
                                                                    "Left Foot",
                                                                    "Left Toe"};

Fault XsensDecoder::fault(std::int64_t& counter, std::size_t offset, const char* reason) {
    ++counter;
    return {offset, reason};
}

void XsensDecoder::restart() {
    have_pending_ = false;
    delivered_any_ = false;
    character_ = requested_character_;
}

bool XsensDecoder::is_restart(std::uint32_t sample, std::uint32_t time_ms, std::uint32_t than_sample,
                              std::uint32_t than_time_ms) {
    const auto since = static_cast<std::int32_t>(sample - than_sample);
    const auto time_since = static_cast<std::int32_t>(time_ms - than_time_ms);
    assert(since < 0);
    return since < -kMaxLateSamples || time_since < -kMaxLateTimeMs;
}

void XsensDecoder::start_pose(std::uint32_t sample, std::uint32_t time_ms) {
    pending_.sample = sample;
    pending_.time_ms = time_ms;
    pending_.character = character_;
    have_pending_ = true;
    have_segments_ = have_datagrams_ = 0;
    last_datagram_ = -1;
}

Fault XsensDecoder::feed(std::span<const std::uint8_t> d) {
    ++counters_.datagrams;
    const std::size_t size = d.size();
    if (size < 6 || std::memcmp(d.data(), "MXTP", 4) != 0 || !is_digit(d[4]) || !is_digit(d[5]))
        return fault(counters_.not_mxtp, 0, "no \"MXTP\" and two digits");
    if (size < static_cast<std::size_t>(kMvnHeaderBytes))
        return fault(counters_.truncated, size, "shorter than its header");
    if (d[4] != '0' || d[5] != '2') {
        ++counters_.other_types;
        return {};
    }
    const std::uint32_t sample = be32(d.data() + 6);
    const int datagram = d[10] & 0x7f;
    const bool last = (d[10] & 0x80) != 0;
    const std::size_t items = d[11];
    const std::uint32_t time_ms = be32(d.data() + 12);
    const int character = d[16];
    const std::size_t payload = (std::size_t{d[22]} << 8) | d[23];
    const std::size_t need = kMvnHeaderBytes + items * kMvnSegmentBytes;
    // The payload size is 0 from MVN before 2019 (the bytes were reserved).
    if (size < need || (payload != 0 && kMvnHeaderBytes + payload > size))
        return fault(counters_.truncated, size, "shorter than its items or payload size say");
    if (size > need || (payload != 0 && kMvnHeaderBytes + payload != size))
        return fault(counters_.wrong_sizes, payload != 0 ? 22 : 11, "longer than its items or payload size say");
    if (datagram >= kMaxDatagramsPerPose) return fault(counters_.bad_values, 10, "a datagram index past the limit");

    if (character_ < 0) character_ = character;
    if (character != character_) {
        ++counters_.other_characters;
        listener_.other_character(character);
        return {};
    }
    // Which pose it belongs to: wrap-aware, as the counter is 32 bits.
    if (delivered_any_) {
        const auto since = static_cast<std::int32_t>(sample - last_delivered_);
        if (since == 0) return {};  // the rest of a pose delivered (props, fingers)
        if (since < 0) {
            if (!is_restart(sample, time_ms, last_delivered_, last_delivered_time_ms_)) {
                ++counters_.late;
                return {};
            }
            ++counters_.sender_restarts;
            delivered_any_ = false;
            have_pending_ = false;
        }
    }
    if (have_pending_ && sample != pending_.sample) {
        if (static_cast<std::int32_t>(sample - pending_.sample) < 0) {
            if (!is_restart(sample, time_ms, pending_.sample, pending_.time_ms)) {
                ++counters_.late;
                return {};
            }
            ++counters_.sender_restarts;
        }
        ++counters_.incomplete_poses;  // a newer pose (or a new run) began before this one was whole
        have_pending_ = false;
    }

    // The segments, checked before any is taken: a datagram is taken whole or not at all.
    for (std::size_t i = 0; i < items; ++i) {
        const std::uint8_t* s = d.data() + kMvnHeaderBytes + i * kMvnSegmentBytes;
        const auto id = static_cast<std::int32_t>(be32(s));
        if (id < 1 || id > kMaxSegmentId) return fault(counters_.bad_values, s - d.data(), "a segment id out of range");
        if (id > kMvnSegmentCount) continue;  // a prop or a finger segment
        float norm = 0;
        for (int k = 0; k < 7; ++k) {
            const float v = be_float(s + 4 + 4 * k);
            if (!(std::fabs(v) <= kMaxPosition))
                return fault(counters_.bad_values, s - d.data() + 4 + 4 * k, "a value not finite or huge");
            if (k >= 3) norm += v * v;
        }
        if (!(std::fabs(norm - 1) <= kUnitTolerance))
            return fault(counters_.bad_values, s - d.data() + 16, "a rotation not a unit quaternion");
    }
    if (!have_pending_) start_pose(sample, time_ms);
    for (std::size_t i = 0; i < items; ++i) {
        const std::uint8_t* s = d.data() + kMvnHeaderBytes + i * kMvnSegmentBytes;
        const auto id = static_cast<std::int32_t>(be32(s));
        if (id > kMvnSegmentCount) continue;
        MvnSegmentPose& seg = pending_.segments[static_cast<std::size_t>(id - 1)];
        for (int k = 0; k < 3; ++k) seg.p[k] = be_float(s + 4 + 4 * k);
        float norm = 0;
        for (int k = 0; k < 4; ++k) norm += (seg.q[k] = be_float(s + 16 + 4 * k)) * seg.q[k];
        const float inv = 1.0f / std::sqrt(norm);
        for (float& c : seg.q) c *= inv;
        have_segments_ |= 1u << (id - 1);
    }
    have_datagrams_ |= 1u << datagram;
    if (last) last_datagram_ = datagram;
    constexpr std::uint32_t kWholeBody = (1u << kMvnSegmentCount) - 1;
    if (have_segments_ == kWholeBody) {
        have_pending_ = false;
        delivered_any_ = true;
        last_delivered_ = sample;
        last_delivered_time_ms_ = pending_.time_ms;
        ++counters_.poses;
        listener_.pose(pending_);
        return {};
    }
    // Every datagram up to the last came and the body is not whole: the sender lacks segments.
    if (last_datagram_ >= 0 && have_datagrams_ == (2u << last_datagram_) - 1) {
        ++counters_.incomplete_poses;
        have_pending_ = false;
    }
    return {};
}

}  // namespace kinedex::drivers
