#include "kinedex/firmware_host/device_skeleton.hpp"

#include <cmath>
#include <cstring>

#include "kinedex/core/runtime/rotation.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"

namespace kinedex::proto {

Descriptor descriptor_for(const Skeleton& sk, double fps, bool z_up, const std::string& name) {
    Descriptor d;
    d.device_name = name;
    d.fps = static_cast<float>(fps);
    d.z_up = z_up;
    for (const SkeletonNode& n : sk.nodes) {
        JointDescriptor j;
        j.name = n.name;
        j.parent = static_cast<std::int16_t>(n.parent);
        for (int a = 0; a < 3; ++a) j.offset[a] = static_cast<float>(n.offset[a]);
        j.bone_end = n.bone_end;
        j.end_site = n.end_site;
        d.joints.push_back(j);
    }
    return d;
}

void device_frame_for(const Skeleton& sk, const float* ch, DeviceFrame& out) {
    out.rotations.resize(sk.nodes.size());
    for (std::size_t i = 0; i < sk.nodes.size(); ++i) {
        const SkeletonNode& n = sk.nodes[i];
        const Eigen::Matrix3d m = local_rotation(n, ch);
        double r[3][3];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) r[a][b] = m(a, b);
        out.rotations[i] = to_fixed_quaternion(r);
        if (i == 0)
            for (int a = 0; a < 3; ++a)
                out.root_position[a] = static_cast<float>(n.offset[a]) * (n.bone_end ? 1.0f : 0.0f) +
                                       (n.translation[a] >= 0 ? ch[n.translation[a]]
                                                              : (n.bone_end ? 0.0f : static_cast<float>(n.offset[a])));
    }
}

Skeleton skeleton_for(const Descriptor& d) {
    Skeleton sk;
    int channel = 3;
    for (std::size_t i = 0; i < d.joints.size(); ++i) {
        const JointDescriptor& j = d.joints[i];
        SkeletonNode n;
        n.name = j.name;
        n.parent = j.parent;
        n.offset = Eigen::Vector3d(j.offset[0], j.offset[1], j.offset[2]);
        n.bone_end = j.bone_end;
        n.end_site = j.end_site;
        if (i == 0) {
            n.translation = {0, 1, 2};
            if (n.bone_end) n.offset.setZero();  // the root position is absolute on the wire
        }
        n.first_channel = i == 0 ? 0 : channel;
        if (!j.end_site) {
            for (Axis a : {Axis::z, Axis::x, Axis::y}) n.rotation.push_back({a, channel++});
        }
        n.channel_count = (i == 0 ? 3 : 0) + static_cast<int>(n.rotation.size());
        sk.nodes.push_back(std::move(n));
    }
    sk.channel_count = channel;
    return sk;
}

void rotation_frame_for(const DeviceFrame& f, float* frame) {
    for (int a = 0; a < 3; ++a) frame[a] = f.root_position[a];
    float* q = frame + kRotationFrameHeader;
    for (const auto& r : f.rotations) {
        // Normalized here, once per joint, as core's kinematics expects unit quaternions;
        // in float, four components at once (the Q30 scale cancels).
        const FloatLanes v = __builtin_convertvector(IntLanes{r[0], r[1], r[2], r[3]}, FloatLanes);
        const FloatLanes squares = v * v;
        const float n = std::sqrt((squares[0] + squares[1]) + (squares[2] + squares[3]));
        const FloatLanes unit = n > 0 ? v / n : FloatLanes{1, 0, 0, 0};
        std::memcpy(q, &unit, sizeof unit);
        q += 4;
    }
}

}  // namespace kinedex::proto
