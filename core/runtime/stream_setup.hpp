// What a stream of frames is, agreed once before its first frame (as in a PiPo chain): the
// skeleton, its rig map, up axis, rate and rest-pose body units, and how a frame's values
// encode the pose. A plain object that the per-frame path only reads; the offline side
// builds it from a motion file (core/offline/motion_setup.hpp), a device or a network
// sender from what it announces.
#pragma once
#include <string>

#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/rig.hpp"
#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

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

}  // namespace kinedex
