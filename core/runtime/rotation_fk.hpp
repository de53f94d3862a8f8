// Forward kinematics from local joint rotations given as unit quaternions, the form a
// sensor suit sends: no angles, so no sines or cosines per frame, and no round trip
// through Euler channels.
#pragma once
#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "kinedex/core/runtime/kinematics.hpp"
#include "kinedex/core/runtime/rig.hpp"
#include "kinedex/core/runtime/sincos.hpp"
#include "kinedex/core/runtime/skeleton.hpp"
#include "kinedex/core/runtime/vec3.hpp"

namespace kinedex {

// Values per node in a rotation frame: w, x, y, z of the node's local rotation (a unit
// quaternion: the producer normalizes), the
// matrix that maps the node's frame to its parent's (for an ASF bone the axis-conjugated
// C R C^T), in skeleton node order. The frame starts with the root position (3 values).
inline constexpr int kRotationFrameHeader = 3;
inline int rotation_frame_size(const Skeleton& sk) {
    return kRotationFrameHeader + 4 * static_cast<int>(sk.nodes.size());
}

// Prepared once per skeleton and rig map (nodes no standard joint depends on dropped),
// immutable after, and shared; a run writes only the caller's Context, so each frame is
// one call without allocation.
class RotationFkPlan {
public:
    // Scratch for runs of one plan: global rotations and positions, and the positions as
    // JointOutput reads them.
    class Context {
    public:
        Context() = default;
        explicit Context(const RotationFkPlan& plan);

    private:
        friend class RotationFkPlan;
        std::vector<FloatLanes> rot_;  // global rotations (w, x, y, z)
        std::vector<FloatLanes> pos_;  // global positions (0, x, y, z)
        std::vector<float> xyz_;
    };

    RotationFkPlan() = default;
    RotationFkPlan(const Skeleton& sk, const RigMap& map, bool z_up);
    // Values a frame holds (rotation_frame_size of the skeleton).
    int frame_size() const { return frame_size_; }
    // Standard joints of one frame laid out as above into out[0, kJointCount).
    void run(std::span<const float> frame, std::span<Vec3> out, Context& context) const;

private:
    struct Node {
        int parent = -1;  // slot of the parent, -1 for the root
        int source = 0;   // node index in the skeleton (where its quaternion is)
        bool bone_end = false;
        FloatLanes offset;  // (0, x, y, z)
    };
    std::vector<Node> nodes_;
    JointOutput output_;
    int frame_size_ = 0;
};

}  // namespace kinedex
