#include "kinedex/core/runtime/template_features.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "kinedex/core/runtime/detail/relational.hpp"
#include "kinedex/core/runtime/detail/tracker_steps.hpp"

namespace kinedex {

using namespace relational;

namespace {

float degrees_cos(float degrees) {
    return std::cos(degrees * 3.14159265358979f / 180.0f);
}
const float kCos50 = degrees_cos(50), kCos45 = degrees_cos(45);
const float kCos60 = degrees_cos(60), kCos70 = degrees_cos(70);
const float kCos110 = degrees_cos(110), kCos120 = degrees_cos(120);
const float kCos150 = degrees_cos(150), kCos155 = degrees_cos(155);

// |v_i| >= threshold, without a square root.
template <class V>
bool speed_at_least(const V& v, int i, float threshold) {
    return dot(v[i], v[i]) >= threshold * threshold;
}

}  // namespace

void TemplateFeatureTracker::reset(const BodyUnits& units, double fps) {
    u_ = units;
    fps_ = static_cast<float>(fps);
    slow_window_ = window_for(fps, 0.25);
    medium_window_ = window_for(fps, 0.1);
    const int longest = std::max(slow_window_, medium_window_);
    history_.assign(static_cast<std::size_t>(longest) + 1, {});
    ring_.reset(longest + 1);
    state_ = 0;
}

void TemplateFeatureTracker::track(const Vec3* p, std::array<Vec3, kTracked>& out) const {
    out = {// 250 ms
           p[rwrist] - p[lhip], p[lwrist] - p[lhip], p[rwrist] - p[neck], p[lwrist] - p[neck],
           // 100 ms
           p[lwrist] - p[rwrist], p[rfingers], p[lfingers], p[lankle] - p[rhip], p[rankle] - p[rhip], p[rtoes],
           p[rankle], p[ltoes], p[lankle],
           // one frame
           p[root] - p[rwrist], p[root] - p[lwrist], p[root]};
}

TemplateCode TemplateFeatureTracker::step(const Vec3* p) {
    assert(!history_.empty() && "reset() before step()");
    const int slot = ring_.slot();
    track(p, history_[static_cast<std::size_t>(slot)]);
    // Trailing-window velocities v(t) = (x(t) - x(t-k)) fs / k, k = min(t, w), per group.
    Velocities v{};
    auto velocities = [&](int from, int to, int window) {
        const int k = std::min(ring_.held(), window);
        if (k == 0) return;
        const auto& old = history_[static_cast<std::size_t>(ring_.back(k))];
        for (int i = from; i < to; ++i)
            v[i] = trailing_velocity(history_[static_cast<std::size_t>(slot)][i], old[i], k, fps_);
    };
    velocities(0, kSlow, slow_window_);
    velocities(kSlow, kSlow + kMedium, medium_window_);
    velocities(kSlow + kMedium, kTracked, 1);
    ring_.advance();
    TemplateCode out = 0;
    const Heights h = heights_of(p);
    upper(p, v, out);
    lower(p, v, h, out);
    mixed(p, v, h, out);
    return out;
}

// The lowest and highest joints, for the "foot high", "hand low" and "body low" features.
TemplateFeatureTracker::Heights TemplateFeatureTracker::heights_of(const Vec3* p) {
    float ymin_body = p[0].y, ymax = p[0].y;  // over all joints but the hands' two pairs
    for (int j = 0; j < static_cast<int>(kJointCount); ++j) {
        if (j == lwrist || j == lfingers || j == rwrist || j == rfingers) continue;
        ymin_body = std::min(ymin_body, p[j].y);
        ymax = std::max(ymax, p[j].y);
    }
    const float ymin_but_right = std::min({ymin_body, p[lwrist].y, p[lfingers].y});
    const float ymin_but_left = std::min({ymin_body, p[rwrist].y, p[rfingers].y});
    const float ymin = std::min(ymin_but_right, ymin_but_left);
    ymax = std::max({ymax, p[lwrist].y, p[lfingers].y, p[rwrist].y, p[rfingers].y});
    return {ymin_but_right, ymin_but_left, ymin, ymax};
}

// F1-F14 (bits 0-13).
void TemplateFeatureTracker::upper(const Vec3* p, const Velocities& v, TemplateCode& out) {
    TemplateCode& s = state_;
    const float hl_l = u_.humerus_l, hl_r = u_.humerus_r;
    {
        // Hands moving forward: the torso's forward normal, velocity relative to lhip.
        const float fr = nmove_velocity(p[neck], p[rhip], p[lhip], v[0]);
        const float fl = nmove_velocity(p[neck], p[rhip], p[lhip], v[1]);
        robust(s, out, 0, fr > 1.8f * hl_l, fr > 1.3f * hl_l);
        robust(s, out, 1, fl > 1.8f * hl_l, fl > 1.3f * hl_l);
    }
    {
        const float hr = normal_plane_distance(p[chest], p[neck], p[neck], p[rwrist]);
        const float hl = normal_plane_distance(p[chest], p[neck], p[neck], p[lwrist]);
        robust(s, out, 2, hr >= 0.2f * u_.chest_length, hr >= 0.0f);
        robust(s, out, 3, hl >= 0.2f * u_.chest_length, hl >= 0.0f);
        const float ur = move_velocity(p[chest], p[neck], v[2]);
        const float ul = move_velocity(p[chest], p[neck], v[3]);
        robust(s, out, 4, ur > 1.8f * hl_l, ur > 1.3f * hl_l);
        robust(s, out, 5, ul > 1.8f * hl_l, ul > 1.3f * hl_l);
    }
    {
        const Vec3 ru = p[rshoulder] - p[relbow], rf = p[rwrist] - p[relbow];
        const Vec3 lu = p[lshoulder] - p[lelbow], lf = p[lwrist] - p[lelbow];
        robust(s, out, 6, angle_at_most_obtuse(ru, rf, kCos110), angle_at_most_obtuse(ru, rf, kCos120));
        robust(s, out, 7, angle_at_most_obtuse(lu, lf, kCos110), angle_at_most_obtuse(lu, lf, kCos120));
    }
    {
        const float apart = std::abs(normal_plane_distance(p[lshoulder], p[rshoulder], p[lwrist], p[rwrist]));
        robust(s, out, 8, apart >= 2.5f * u_.shoulder_width, apart >= 2.0f * u_.shoulder_width);
        const float together = move_velocity(p[lwrist], p[rwrist], v[4]);
        robust(s, out, 9, together >= 1.4f * hl_r, together >= 1.2f * hl_r);
        // Moving away from the root: the velocity of root - wrist along wrist -> root.
        const float ar = move_velocity(p[rwrist], p[root], v[13]);
        const float al = move_velocity(p[lwrist], p[root], v[14]);
        robust(s, out, 10, ar >= 1.4f * hl_r, ar >= 1.2f * hl_r);
        robust(s, out, 11, al >= 1.4f * hl_r, al >= 1.2f * hl_r);
    }
    robust(s, out, 12, speed_at_least(v, 5, 2.5f * hl_r), speed_at_least(v, 5, 2.0f * hl_r));
    // F14 uses the left humerus (the reference scales by the right one: a bug, spec §0).
    robust(s, out, 13, speed_at_least(v, 6, 2.5f * hl_l), speed_at_least(v, 6, 2.0f * hl_l));
}

// F15-F26 (bits 14-25).
void TemplateFeatureTracker::lower(const Vec3* p, const Velocities& v, const Heights& h, TemplateCode& out) {
    TemplateCode& s = state_;
    const float hl_r = u_.humerus_r;
    {
        const float br = plane_distance(p[root], p[lhip], p[lankle], p[rankle]);
        const float bl = plane_distance(p[root], p[rankle], p[rhip], p[lankle]);
        robust(s, out, 14, br >= 0.375f * hl_r, br >= 0.0f);
        robust(s, out, 15, bl >= 0.375f * hl_r, bl >= 0.0f);
        const float rr = p[rtoes].y - h.ymin, rl = p[ltoes].y - h.ymin;
        robust(s, out, 16, rr >= 1.2f * hl_r, rr >= 1.0f * hl_r);
        robust(s, out, 17, rl >= 1.2f * hl_r, rl >= 1.0f * hl_r);
    }
    {
        const float apart = std::abs(normal_plane_distance(p[lhip], p[rhip], p[lankle], p[rankle]));
        robust(s, out, 18, apart >= 2.1f * hl_r, apart >= 1.8f * hl_r);
    }
    {
        const Vec3 rt = p[rhip] - p[rknee], rs = p[rankle] - p[rknee];
        const Vec3 lt = p[lhip] - p[lknee], ls = p[lankle] - p[lknee];
        robust(s, out, 19, angle_at_most_obtuse(rt, rs, kCos110), angle_at_most_obtuse(rt, rs, kCos120));
        robust(s, out, 20, angle_at_most_obtuse(lt, ls, kCos110), angle_at_most_obtuse(lt, ls, kCos120));
    }
    {
        const float c = normal_plane_distance(p[lhip], p[rhip], p[lhip], p[rankle]) -
                        normal_plane_distance(p[lhip], p[rhip], p[lhip], p[lankle]);
        robust(s, out, 21, c <= -0.125f * u_.hip_width, c <= 0.0f);
        const float vl = move_velocity(p[lhip], p[rhip], v[7]), vr = move_velocity(p[lhip], p[rhip], v[8]);
        robust(s, out, 22, vl - vr >= 1.5f * hl_r, vl - vr >= 1.3f * hl_r);
        robust(s, out, 23, vr - vl >= 1.5f * hl_r, vr - vl >= 1.3f * hl_r);
    }
    robust(s, out, 24, speed_at_least(v, 9, 2.5f * hl_r) && speed_at_least(v, 10, 2.5f * hl_r),
           speed_at_least(v, 9, 2.0f * hl_r) && speed_at_least(v, 10, 2.0f * hl_r));
    robust(s, out, 25, speed_at_least(v, 11, 2.5f * hl_r) && speed_at_least(v, 12, 2.5f * hl_r),
           speed_at_least(v, 11, 2.0f * hl_r) && speed_at_least(v, 12, 2.0f * hl_r));
}

// F27-F39 (bits 26-38).
void TemplateFeatureTracker::mixed(const Vec3* p, const Velocities& v, const Heights& h, TemplateCode& out) {
    TemplateCode& s = state_;
    const float hl_l = u_.humerus_l, hl_r = u_.humerus_r;
    const Vec3 spine = p[neck] - p[root];
    {
        // Humerus abducted: its angle to the spine below 150 degrees (more than 30 from hanging).
        const float cr = cos_angle(spine, p[relbow] - p[rshoulder]);
        const float cl = cos_angle(spine, p[lelbow] - p[lshoulder]);
        robust(s, out, 26, cr > kCos150, cr > kCos155);
        robust(s, out, 27, cl > kCos150, cl > kCos155);
        // Femur abducted: the thigh (knee -> hip) more than 50 degrees from the spine.
        const float fr = cos_angle(spine, p[rhip] - p[rknee]);
        const float fl = cos_angle(spine, p[lhip] - p[lknee]);
        robust(s, out, 28, fr < kCos50, fr < kCos45);
        robust(s, out, 29, fl < kCos50, fl < kCos45);
    }
    {
        const float d = plane_distance(p[lankle], p[neck], p[rankle], p[root]);
        robust(s, out, 30, d < -0.5f * hl_r, d < -0.35f * hl_r);
        // Spine horizontal: its angle to the vertical within [70, 110] (lenient [60, 120]).
        const float c = std::abs(cos_angle(spine, Vec3{0, 1, 0}));
        robust(s, out, 31, c <= kCos70, c <= kCos60);
    }
    {
        const float lr = p[rfingers].y - h.ymin_but_right, ll = p[lfingers].y - h.ymin_but_left;
        robust(s, out, 32, lr < 1.2f * hl_r, lr < 1.4f * hl_r);
        robust(s, out, 33, ll < 1.2f * hl_r, ll < 1.4f * hl_r);
    }
    {
        const float rot = plane_distance(p[rhip], p[lhip], p[neck], p[lshoulder]) -
                          plane_distance(p[rhip], p[lhip], p[neck], p[rshoulder]);
        robust(s, out, 34, rot > 0.40f * hl_l, rot > 0.35f * hl_l);
        robust(s, out, 35, rot < -0.40f * hl_l, rot < -0.35f * hl_l);
    }
    {
        const float extent = h.ymax - h.ymin;
        robust(s, out, 36, extent <= 0.8f * u_.body_length, extent <= 0.9f * u_.body_length);
        const Joint ends[6] = {lankle, rankle, lwrist, rwrist, headtop, root};
        float widest2 = 0;
        for (int a = 0; a < 6; ++a)
            for (int b = a + 1; b < 6; ++b) {
                const float dx = p[ends[a]].x - p[ends[b]].x, dz = p[ends[a]].z - p[ends[b]].z;
                widest2 = std::max(widest2, dx * dx + dz * dz);
            }
        robust(s, out, 37, widest2 >= 3.25f * 3.25f * hl_r * hl_r, widest2 >= 3.0f * 3.0f * hl_r * hl_r);
    }
    robust(s, out, 38, speed_at_least(v, 15, 2.3f * hl_r), speed_at_least(v, 15, 2.0f * hl_r));
}

}  // namespace kinedex
