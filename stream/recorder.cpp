#include "kinedex/stream/recorder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/core/runtime/rotation_fk.hpp"

namespace kinedex::stream {
namespace {

bool is_zxy(const SkeletonNode& n) {
    return n.rotation.size() == 3 && n.rotation[0].axis == Axis::z && n.rotation[1].axis == Axis::x &&
           n.rotation[2].axis == Axis::y;
}

// M = Rz(a) Rx(b) Ry(c): m(2,1) = sin b, m(2,0) = -cos b sin c, m(2,2) = cos b cos c,
// m(0,1) = -sin a cos b, m(1,1) = cos a cos b.
void zxy_angles(const float* wxyz, float* a_b_c) {
    const Eigen::Matrix3d m = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
    a_b_c[0] = static_cast<float>(std::atan2(-m(0, 1), m(1, 1)));
    a_b_c[1] = static_cast<float>(std::asin(std::clamp(m(2, 1), -1.0, 1.0)));
    a_b_c[2] = static_cast<float>(std::atan2(-m(2, 0), m(2, 2)));
}

}  // namespace

Recorder::Recorder(const StreamSetup& setup) : setup_(setup) {
    const Skeleton& sk = setup_.skeleton;
    if (sk.nodes.empty() ||
        std::any_of(sk.nodes.begin(), sk.nodes.end(), [](const SkeletonNode& n) { return n.bone_end; }))
        throw Error(setup_.name + ": an ASF-style skeleton (bone ends) cannot be recorded as BVH");
    if (setup_.encoding == FrameEncoding::local_rotations)
        for (const SkeletonNode& n : sk.nodes)
            if (!n.end_site && !is_zxy(n))
                throw Error(setup_.name + ": joint " + n.name + " has no Z-X-Y rotation channels");
    row_.resize(static_cast<std::size_t>(sk.channel_count));
}

bool Recorder::push_wait(SkeletonFrame& frame) {
    const Skeleton& sk = setup_.skeleton;
    if (setup_.encoding == FrameEncoding::channels) {
        std::copy(frame.channels.begin(), frame.channels.begin() + sk.channel_count, row_.begin());
    } else {
        const float* q = frame.channels.data() + kRotationFrameHeader;
        std::fill(row_.begin(), row_.end(), 0.0f);
        for (std::size_t i = 0; i < sk.nodes.size(); ++i) {
            const SkeletonNode& n = sk.nodes[i];
            if (n.end_site) continue;
            float angles[3];
            zxy_angles(q + 4 * i, angles);
            for (int k = 0; k < 3; ++k) row_[static_cast<std::size_t>(n.rotation[k].channel)] = angles[k];
            if (i == 0)
                for (int a = 0; a < 3; ++a)
                    if (n.translation[a] >= 0) row_[static_cast<std::size_t>(n.translation[a])] = frame.channels[a];
        }
    }
    if (first_index_ < 0) first_index_ = frame.index;
    const std::int64_t at = frame.index - first_index_;
    std::int64_t have = frames_.load(std::memory_order_relaxed);
    if (at < have) return true;  // older than what is recorded: the source's late frame
    // Frames the source skipped repeat the last one, so the rate holds.
    const std::size_t width = row_.size();
    while (have < at) {
        const std::size_t end = channels_.size();
        channels_.resize(end + width);
        std::copy_n(channels_.begin() + static_cast<std::ptrdiff_t>(end - width), width,
                    channels_.begin() + static_cast<std::ptrdiff_t>(end));
        ++have;
    }
    channels_.insert(channels_.end(), row_.begin(), row_.end());
    frames_.store(have + 1, std::memory_order_release);
    return true;
}

Motion Recorder::motion(const std::string& path) const {
    Motion m;
    m.path = path;
    m.skeleton = setup_.skeleton;
    m.fps = setup_.fps;
    m.frames = static_cast<int>(frames());
    m.channels = channels_;
    return m;
}

}  // namespace kinedex::stream
