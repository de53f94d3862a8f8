// What flows through the pipeline: fixed-size frames (no allocation per frame) and the
// stream's attributes, agreed once before the first frame (as in a PiPo chain).
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "core/offline/poses.hpp"
#include "core/offline/rig_map.hpp"
#include "core/runtime/features.hpp"
#include "core/runtime/kinematics.hpp"
#include "core/runtime/skeleton.hpp"

namespace kinedex::stream {

inline constexpr int kMaxChannels = 384;  // enough for 64 joints with 6 channels each

struct SkeletonFrame {
    std::int64_t index = 0;       // frame number in the stream, from 0, set by the source (gaps allowed)
    std::int64_t arrival_ns = 0;  // steady-clock time the frame entered the pipeline
    std::int32_t channel_count = 0;
    std::array<float, kMaxChannels> channels{};  // per the stream's FrameEncoding
};

// A frame after forward kinematics: what the pipeline's queue carries.
struct PoseFrame {
    std::int64_t index = 0;
    std::int64_t arrival_ns = 0;
    // Set: the joints are not computed yet, and the per-frame stage runs the kinematics
    // from these channel values (which outlive the stream: a file replayed at full speed).
    const float* channels = nullptr;
    std::array<Vec3, kJointCount> joints{};
};

// What a frame's values are, agreed once for the stream.
enum class FrameEncoding {
    channels,         // the skeleton's channel values (radians), as in its file
    local_rotations,  // root position, then a unit quaternion per node (core/rotation_fk.hpp)
};

// Stream attributes: the skeleton, its mapping, rate and body units, fixed for the stream.
struct StreamSetup {
    Skeleton skeleton;
    RigMap rig;
    bool z_up = false;
    FrameEncoding encoding = FrameEncoding::channels;
    double fps = 120.0;
    BodyUnits units;
    std::string name;  // for messages: a file or a device
};

// The setup for a motion file's skeleton (rest-pose body units, as offline).
StreamSetup setup_for(const Motion& m, UpAxis up = UpAxis::automatic);

struct Trigger {
    std::int32_t pattern = 0;  // index into the pipeline's patterns
    std::int64_t frame = 0;    // the frame that fired it
    double t = 0;              // its time in the stream, seconds
    std::int64_t arrival_ns = 0;
    float score = 0;
};

}  // namespace kinedex::stream
