#include "kinedex/core/offline/dtw_peer.hpp"

#include <cmath>
#include <limits>

#include "kinedex/core/offline/poses.hpp"

namespace kinedex {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

float pose_cost(const PoseVector& a, const PoseVector& b) {
    float s = 0;
    for (std::size_t j = 0; j < kJointCount; ++j) s += distance(a[j], b[j]);
    return s / kJointCount;
}

}  // namespace

std::vector<PoseVector> normalized_poses(const Poses& poses, float femur, int k) {
    std::vector<PoseVector> out;
    for (int f = 0; f < poses.frames; f += k) {
        const Vec3* p = poses.frame(f);
        Vec3 side = p[lhip] - p[rhip];
        float len = std::sqrt(side.x * side.x + side.z * side.z);
        float c = len > 0 ? side.x / len : 1, s = len > 0 ? side.z / len : 0;  // rotate side onto +X
        PoseVector v;
        for (std::size_t j = 0; j < kJointCount; ++j) {
            Vec3 d = p[j] - p[root];
            v[j] = Vec3{c * d.x + s * d.z, d.y, -s * d.x + c * d.z} * (1.0f / femur);
        }
        out.push_back(v);
    }
    return out;
}

float pose_dtw(const std::vector<PoseVector>& a, const std::vector<PoseVector>& b) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<float> prev(m, kInf), cur(m);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < m; ++j) {
            float best = i == 0 && j == 0 ? 0 : kInf;
            if (i > 0) best = std::min(best, prev[j]);
            if (j > 0) best = std::min(best, cur[j - 1]);
            if (i > 0 && j > 0) best = std::min(best, prev[j - 1]);
            cur[j] = best + pose_cost(a[i], b[j]);
        }
        std::swap(prev, cur);
    }
    return prev[m - 1] / static_cast<float>(n + m);
}

float pose_subsequence_distance(const std::vector<PoseVector>& t, const std::vector<PoseVector>& s) {
    const std::size_t n = t.size();
    std::vector<float> d0(n, kInf), d1(n, kInf), d2(n, kInf);
    float best = kInf;
    for (const PoseVector& col : s) {
        for (std::size_t i = 0; i < n; ++i) {
            const float c = pose_cost(t[i], col) / static_cast<float>(n);
            if (i == 0) {
                d0[0] = c;
                continue;
            }
            float b = d1[i - 1], w = 1;
            if (d2[i - 1] < b) b = d2[i - 1];
            if (i >= 2 && d1[i - 2] < b) b = d1[i - 2], w = 2;
            d0[i] = b + w * c;
        }
        best = std::min(best, d0[n - 1]);
        std::swap(d2, d1);
        std::swap(d1, d0);
    }
    return best;
}

}  // namespace kinedex
