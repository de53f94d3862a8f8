// Axis Neuron / Axis Studio's BVH broadcast (Perception Neuron suits), read from a byte
// stream (TCP) or datagrams (UDP), in either of its forms:
// - binary: a 64-byte header (0xDDFF, version, value count, with-displacement flag,
//   reference flag, avatar id, 32-byte avatar name, frame sequence, 12 reserved bytes,
//   0xEEFF; little-endian), then the values as 32-bit floats;
// - string: "AVATAR_INDEX AVATAR_NAME v1 v2 ... ||".
// The values are the BVH's channels: with displacement six per joint (position, then the
// rotations in the joint's order), without it the root's position and three rotations
// per joint; the hierarchy comes from the BVH file the suit's software exports.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "kinedex/core/runtime/fault.hpp"
#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex::drivers {

inline constexpr int kAxisHeaderBytes = 64;
// The fault of a frame whose value count fits no layout of the skeleton (last_wrong_count()
// says its count).
inline constexpr const char* kAxisWrongCount = "a value count that fits no layout of the skeleton";

// Limits on what the decoder holds and reads (docs/devices.md, "Limits").
class AxisLimits {
public:
    // Values in a frame: 6 per joint for 682 joints, ten times a full Perception Neuron
    // body with fingers (59 joints, 354 values).
    static constexpr int kMaxValues = 4096;
    // A string frame's bytes before its "||": kMaxValues values of 16 characters
    // ("-179.123456" and a space is 12). Past it the search gives up and the bytes are
    // garbage, so a sender of digits without an end costs each byte one look.
    static constexpr std::size_t kMaxStringFrame = 16 * static_cast<std::size_t>(kMaxValues);
    // Bytes of one feed (a TCP read) the decoder has room for without growing.
    static constexpr std::size_t kFeedBytes = 65536;
};

struct AxisCounters {
    std::int64_t frames = 0;
    std::int64_t garbage_bytes = 0;  // skipped while looking for a frame
    std::int64_t wrong_counts = 0;   // a frame whose value count fits no layout of the skeleton
    std::int64_t bad_values = 0;     // not finite or huge
};

class AxisDecoder : public AxisLimits {
public:
    class Listener {
    public:
        virtual ~Listener() = default;
        // A frame's channel values in the skeleton's layout (radians, file units);
        // sequence: the binary header's, or -1 for the string form.
        virtual void frame(const float* channels, std::int64_t sequence) = 0;
    };
    // rest: channel values for what a layout does not carry (the BVH file's first frame).
    AxisDecoder(const Skeleton& skeleton, std::vector<float> rest, Listener& listener);
    // Bytes of a TCP stream (any split), or one datagram.
    void feed(std::span<const std::uint8_t> bytes);
    // A datagram ends what it holds: what is left is garbage.
    void end_of_datagram();
    // Forgets what is held (a new connection): offsets count from its next byte.
    void clear() {
        buffer_.clear();
        searched_to_ = 0;
        offset_ = 0;
    }
    const AxisCounters& counters() const { return counters_; }
    // The last frame or bytes refused (none yet: not failed()), at its byte offset in the
    // connection's stream or the datagram.
    const Fault& last_fault() const { return last_fault_; }
    // The values of the last frame refused for their count, and the counts the skeleton
    // takes: its file's channels, six per joint (with displacement), or the root's position
    // and three per joint (without).
    int last_wrong_count() const { return last_wrong_count_; }
    int file_values() const { return static_cast<int>(channels_.size()); }
    int values_with_displacement() const { return 6 * joints_; }
    int values_without_displacement() const { return 3 + 3 * joints_; }

private:
    // How many bytes a frame at the buffer's start takes; 0: not all here yet; -1: garbage.
    // Negative: that many bytes are garbage.
    long binary_frame(std::span<const std::uint8_t> b);
    long string_frame(std::span<const std::uint8_t> b, std::size_t at);
    void deliver(std::span<const float> values, bool displacement, std::int64_t sequence);

    const Skeleton& skeleton_;
    std::vector<float> rest_, channels_, values_;
    std::vector<char> is_rotation_;
    std::vector<int> joint_of_channel_, slot_in_joint_;
    int joints_ = 0;
    std::vector<std::uint8_t> buffer_;
    std::size_t searched_to_ = 0;  // no "||" begins before this index of buffer_ (past a frame's start)
    std::size_t offset_ = 0;       // the stream's bytes before buffer_[0]
    std::size_t frame_at_ = 0;     // the stream offset of the frame being read
    Listener& listener_;
    AxisCounters counters_;
    Fault last_fault_;
    int last_wrong_count_ = 0;
};

}  // namespace kinedex::drivers
