// Skeletons over the wire: a motion's skeleton as a descriptor (device side), the
// descriptor as a skeleton with Euler channels (host side), and the rotations between.
#pragma once
#include <vector>

#include "kinedex/core/runtime/skeleton.hpp"
#include "kinedex/firmware_host/protocol.hpp"

namespace kinedex::proto {

// The device's view of a skeleton: every node a joint, rotations sent per joint.
Descriptor descriptor_for(const Skeleton& sk, double fps, bool z_up, const std::string& device_name);

// One frame of a motion as the device sends it: each node's local rotation (for ASF bones
// C M C^T, the rotation about the bone's own axes) and the root position.
void device_frame_for(const Skeleton& sk, const float* channels, DeviceFrame& out);

// The host's skeleton for a descriptor: root translation channels 0-2, then three Euler
// channels (Z, X, Y intrinsic) per joint that is not an end site.
Skeleton skeleton_for(const Descriptor& d);
// The frame as core's rotation frame (root position, then a quaternion per joint), for
// forward kinematics straight from the quaternions (no allocation).
void rotation_frame_for(const DeviceFrame& f, float* frame);

}  // namespace kinedex::proto
