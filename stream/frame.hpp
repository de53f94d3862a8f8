// What flows through the pipeline: fixed-size frames (no allocation per frame) and the
// stream's attributes, agreed once before the first frame (as in a PiPo chain).
#pragma once
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <variant>

#include "kinedex/core/runtime/kinematics.hpp"
#include "kinedex/core/runtime/stream_setup.hpp"

namespace kinedex::stream {

inline constexpr int kMaxChannels = 384;  // enough for 64 joints with 6 channels each
// Bodies one stream may carry (Source::performers): each has a per-frame stage of its own,
// allocated when the run starts. A source counts a body beyond them and drops its frames.
inline constexpr int kMaxPerformers = 8;
// The longest performer name a stream keeps (docs/devices.md, "Several performers"): Rokoko
// Studio's actor names and Motive's asset names fit; a longer one is cut to this many bytes
// (the source counts it and says so once).
inline constexpr std::size_t kMaxPerformerNameBytes = 63;

// A performer's name in room of its own: copying one never allocates (a late performer's,
// taken by the sink thread once running).
class PerformerName {
public:
    PerformerName() = default;
    // Cut to kMaxPerformerNameBytes (cut() says so), at a character's start: a name cut
    // inside a UTF-8 sequence would be invalid text in every JSON line that carries it.
    explicit PerformerName(std::string_view name) { assign(name); }
    void assign(std::string_view name) {
        std::size_t size = std::min(name.size(), kMaxPerformerNameBytes);
        cut_ = name.size() > kMaxPerformerNameBytes;
        if (cut_)
            while (size > 0 && (static_cast<unsigned char>(name[size]) & 0xC0) == 0x80) --size;
        size_ = static_cast<std::uint8_t>(size);
        std::copy_n(name.data(), size_, bytes_.data());
        bytes_[size_] = '\0';
    }
    std::string_view view() const { return {bytes_.data(), size_}; }
    const char* c_str() const { return bytes_.data(); }
    bool cut() const { return cut_; }

private:
    std::array<char, kMaxPerformerNameBytes + 1> bytes_{};
    std::uint8_t size_ = 0;
    bool cut_ = false;
};

struct SkeletonFrame {
    std::int64_t index = 0;       // frame number in the stream, from 0, set by the source (gaps allowed)
    std::int64_t arrival_ns = 0;  // steady-clock time the frame entered the pipeline
    // When the source received it off the wire (a network packet's arrival), set by the
    // source for each frame; 0: the push's own time is the arrival.
    std::int64_t received_ns = 0;
    std::int32_t channel_count = 0;
    std::int32_t performer = 0;                  // whose body, below Source::performers()
    std::array<float, kMaxChannels> channels{};  // per the stream's FrameEncoding
};

// A frame after forward kinematics.
struct PoseFrame {
    std::int64_t index = 0;
    std::int64_t arrival_ns = 0;
    std::int32_t performer = 0;
    std::array<Vec3, kJointCount> joints{};
};

// A frame whose kinematics the source left to the per-frame stage: its channel values
// stay where they are until the stream ends (a file replayed at full speed).
struct DeferredFrame {
    std::int64_t index = 0;
    std::int64_t arrival_ns = 0;
    const float* channels = nullptr;  // the stream's frame size of values
    std::int32_t performer = 0;
};

// What the pipeline's frame queue carries: the per-frame stage turns a DeferredFrame into
// a PoseFrame in place before it reads the joints.
using QueuedFrame = std::variant<PoseFrame, DeferredFrame>;

// The stream's attributes and its frames' encoding: plain runtime objects (core/runtime).
using kinedex::FrameEncoding;
using kinedex::StreamSetup;

struct Trigger {
    std::int32_t pattern = 0;  // index into the pipeline's patterns
    std::int64_t frame = 0;    // the frame that fired it
    double t = 0;              // its time in the stream, seconds
    std::int64_t arrival_ns = 0;
    float score = 0;
    // The performer's name when the stream carries several (Source::performers); empty
    // with one. Owned by the pipeline's run.
    std::string_view performer;
    std::int32_t performer_index = 0;  // its number in the stream (Source::performers): 0 with one
};

}  // namespace kinedex::stream
