#include "kinedex/drivers/axis_decoder.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string_view>

namespace kinedex::drivers {
namespace {

constexpr std::size_t kMaxBuffer = 1 << 20;  // bytes held while a frame is incomplete
constexpr float kMaxValue = 1e6f;

std::uint16_t le16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t le32(const std::uint8_t* p) {
    return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24);
}

}  // namespace

AxisDecoder::AxisDecoder(const Skeleton& skeleton, std::vector<float> rest, Listener& listener)
    : skeleton_(skeleton), rest_(std::move(rest)), listener_(listener) {
    rest_.resize(static_cast<std::size_t>(skeleton.channel_count), 0.0f);
    channels_.resize(rest_.size());
    values_.reserve(kMaxValues);
    buffer_.reserve(kMaxStringFrame + kFeedBytes);  // the most held, unless one feed is longer than kFeedBytes
    is_rotation_.assign(rest_.size(), 0);
    joint_of_channel_.assign(rest_.size(), -1);
    slot_in_joint_.assign(rest_.size(), -1);
    for (const SkeletonNode& n : skeleton.nodes) {
        if (n.end_site) continue;
        for (int a = 0; a < 3; ++a)
            if (n.translation[a] >= 0)
                joint_of_channel_[n.translation[a]] = joints_, slot_in_joint_[n.translation[a]] = a;
        for (std::size_t r = 0; r < n.rotation.size() && r < 3; ++r) {
            const int c = n.rotation[r].channel;
            is_rotation_[c] = 1;
            joint_of_channel_[c] = joints_;
            slot_in_joint_[c] = 3 + static_cast<int>(r);
        }
        ++joints_;
    }
}

void AxisDecoder::deliver(std::span<const float> v, bool displacement, std::int64_t sequence) {
    const std::size_t n = v.size(), joints = static_cast<std::size_t>(joints_);
    // The layout from the count (the flag says which of the two Axis layouts it is).
    enum { file, with_displacement, without_displacement } layout;
    if (n == channels_.size() && !(displacement && n == 6 * joints))
        layout = file;
    else if (n == 6 * joints)
        layout = with_displacement;
    else if (n == 3 + 3 * joints)
        layout = without_displacement;
    else {
        ++counters_.wrong_counts;
        last_fault_ = Fault(frame_at_, kAxisWrongCount, "values");
        last_wrong_count_ = static_cast<int>(n);
        return;
    }
    for (float x : v)
        if (!(std::fabs(x) <= kMaxValue)) {
            ++counters_.bad_values;
            last_fault_ = Fault(frame_at_, "a value not finite or huge", "values");
            return;
        }
    const float to_radians = static_cast<float>(std::numbers::pi / 180.0);
    const float scale = static_cast<float>(skeleton_.length_scale);
    for (std::size_t c = 0; c < channels_.size(); ++c) {
        const int joint = joint_of_channel_[c], slot = slot_in_joint_[c];
        float x = rest_[c];
        bool given = true;
        if (layout == file)
            x = v[c];
        else if (joint < 0)
            given = false;
        else if (layout == with_displacement)
            x = v[6 * static_cast<std::size_t>(joint) + static_cast<std::size_t>(slot)];
        else if (slot >= 3)
            x = v[3 + 3 * static_cast<std::size_t>(joint) + static_cast<std::size_t>(slot - 3)];
        else if (joint == 0)
            x = v[static_cast<std::size_t>(slot)];
        else
            given = false;
        channels_[c] = !given ? rest_[c] : is_rotation_[c] ? x * to_radians : x * scale;
    }
    ++counters_.frames;
    listener_.frame(channels_.data(), sequence);
}

long AxisDecoder::binary_frame(std::span<const std::uint8_t> b) {
    if (b.size() < 2) return 0;
    if (b[0] != 0xFF || b[1] != 0xDD) return -1;
    if (b.size() < static_cast<std::size_t>(kAxisHeaderBytes)) return 0;
    if (b[62] != 0xFF || b[63] != 0xEE) return -1;
    const int count = le16(b.data() + 6);
    if (count > kMaxValues) return -1;
    const std::size_t total = kAxisHeaderBytes + 4 * static_cast<std::size_t>(count);
    if (b.size() < total) return 0;
    values_.resize(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) {
        const std::uint32_t bits = le32(b.data() + kAxisHeaderBytes + 4 * i);
        std::memcpy(&values_[static_cast<std::size_t>(i)], &bits, 4);
    }
    deliver(values_, b[8] != 0, le32(b.data() + 46));
    return static_cast<long>(total);
}

long AxisDecoder::string_frame(std::span<const std::uint8_t> b, std::size_t at) {
    // The frame's end: searched for only in what came since the last search (a drip of
    // digits must not have the whole buffer searched again for every byte), and given up
    // after kMaxStringFrame bytes.
    const std::string_view text(reinterpret_cast<const char*>(b.data()), b.size());
    const std::size_t from = searched_to_ > at ? searched_to_ - at : 0;
    const auto end = text.find("||", from);
    if (end == std::string_view::npos) {
        if (b.size() > kMaxStringFrame) return -static_cast<long>(b.size());
        searched_to_ = at + b.size() - 1;  // a '|' at the end may begin "||"
        return 0;
    }
    const long whole = static_cast<long>(end + 2);
    const char* p = text.data();
    const char* const stop = text.data() + end;
    auto skip_space = [&] {
        while (p < stop && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
    };
    // The avatar's index and name, then the values. A frame that cannot be read is skipped
    // whole: read again from its next byte, a run of digits would cost its length squared.
    int index = 0;
    auto r = std::from_chars(p, stop, index);
    if (r.ec != std::errc()) return -whole;
    p = r.ptr;
    skip_space();
    while (p < stop && *p != ' ' && *p != '\t') ++p;
    values_.clear();
    for (skip_space(); p < stop; skip_space()) {
        float x = 0;
        r = std::from_chars(p, stop, x);
        if (r.ec != std::errc() || values_.size() >= static_cast<std::size_t>(kMaxValues)) {
            ++counters_.bad_values;
            last_fault_ = Fault(frame_at_ + static_cast<std::size_t>(p - text.data()),
                                r.ec != std::errc() ? "a value that is not a number" : "more values than a frame holds",
                                "values");
            return whole;
        }
        values_.push_back(x);
        p = r.ptr;
    }
    deliver(values_, false, -1);
    return whole;
}

void AxisDecoder::feed(std::span<const std::uint8_t> bytes) {
    if (buffer_.size() + bytes.size() > kMaxBuffer) {
        counters_.garbage_bytes += static_cast<std::int64_t>(buffer_.size());
        last_fault_ = Fault(offset_, "a frame longer than the decoder holds");
        offset_ += buffer_.size();
        buffer_.clear();
        searched_to_ = 0;
    }
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
    std::size_t at = 0;
    while (at < buffer_.size()) {
        const std::uint8_t c = buffer_[at];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
            ++at;
            continue;
        }
        const std::span<const std::uint8_t> rest(buffer_.data() + at, buffer_.size() - at);
        frame_at_ = offset_ + at;
        const long used = c == 0xFF ? binary_frame(rest) : (c >= '0' && c <= '9') ? string_frame(rest, at) : -1;
        if (used == 0) break;  // the rest of the frame is still to come
        if (used < 0) {        // that many bytes of garbage
            counters_.garbage_bytes -= used;
            if (!last_fault_ || last_fault_.offset() != frame_at_)  // unless the frame said what was wrong
                last_fault_ = Fault(frame_at_, "bytes that begin no frame of either form");
            at += static_cast<std::size_t>(-used);
            continue;
        }
        at += static_cast<std::size_t>(used);
    }
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(at));
    offset_ += at;
    searched_to_ = searched_to_ > at ? searched_to_ - at : 0;
}

void AxisDecoder::end_of_datagram() {
    if (!buffer_.empty()) last_fault_ = Fault(offset_, "a frame cut short by the datagram's end");
    counters_.garbage_bytes += static_cast<std::int64_t>(buffer_.size());
    clear();
}

}  // namespace kinedex::drivers
