#include "kinedex/core/offline/poses.hpp"

#include <algorithm>
#include <cmath>

#include "kinedex/core/offline/detail/huge_pages.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/template_features.hpp"

namespace kinedex {

bool detect_z_up(const Skeleton& sk, const RigMap& map, const float* first_frame) {
    std::vector<Eigen::Vector3d> p;
    node_positions(sk, first_frame, p);
    Eigen::Vector3d feet = 0.5 * (p[map.node[lankle]] + p[map.node[rankle]]);
    Eigen::Vector3d up = p[map.node[head]] - feet;
    return std::abs(up.z()) > std::abs(up.y()) && up.z() > 0;
}

bool is_z_up(const Motion& m, const RigMap& map, UpAxis up) {
    return up == UpAxis::z || (up == UpAxis::automatic && m.frames > 0 && detect_z_up(m.skeleton, map, m.frame(0)));
}

Poses compute_poses(const Motion& m, const RigMap& map, UpAxis up) {
    Poses poses;
    poses.fps = m.fps;
    poses.frames = m.frames;
    const std::size_t joints = static_cast<std::size_t>(m.frames) * kJointCount;
    poses.joints.reserve(joints);
    advise_huge_pages(poses.joints.data(), joints * sizeof(Vec3));
    poses.joints.resize(joints);
    const FkPlan plan(m.skeleton, map, is_z_up(m, map, up));
    FkPlan::Context context(plan);
    for (int f = 0; f < m.frames; f += kFkLanes) {
        const int count = std::min(kFkLanes, m.frames - f);
        plan.run_block(m.frame_values(f, count), count,
                       std::span(poses.frame(f), static_cast<std::size_t>(count) * kJointCount), context);
    }
    return poses;
}

// Blocks of four frames: the offline pass, bit for bit the live tracker's.
std::vector<FrameCodes> compute_features(const Poses& poses, const BodyUnits& units) {
    std::vector<FrameCodes> out(static_cast<std::size_t>(poses.frames));
    FeatureTracker tracker(units, poses.fps);
    for (int f0 = 0; f0 < poses.frames; f0 += FeatureTracker::kBlock) {
        const int count = std::min(FeatureTracker::kBlock, poses.frames - f0);
        const Vec3* frames[FeatureTracker::kBlock];
        for (int l = 0; l < count; ++l) frames[l] = poses.frame(f0 + l);
        tracker.step_block(frames, count, out.data() + f0);
    }
    return out;
}

std::vector<TemplateCode> compute_template_features(const Poses& poses, const BodyUnits& units) {
    return track_poses<TemplateFeatureTracker>(poses, units);
}

std::vector<DirectionCode> compute_direction_features(const Poses& poses, const BodyUnits& units) {
    return track_poses<DirectionFeatureTracker>(poses, units);
}

}  // namespace kinedex
