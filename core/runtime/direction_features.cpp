#include "kinedex/core/runtime/direction_features.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "kinedex/core/runtime/detail/relational.hpp"
#include "kinedex/core/runtime/detail/tracker_steps.hpp"

namespace kinedex {

namespace {

constexpr float kDegreesPerRadian = 57.2957795130823f;

// The forearm's angle across the body, degrees: elbow to wrist in the plane of the
// shoulders' axis `side` (unit, towards the left shoulder) and the vertical, 0 straight up,
// + towards the left shoulder; and whether it counts: raised in that plane (the wrist above
// the elbow there) and lying in it enough for the angle to mean anything (kSwingInPlane).
// Counted angles lie within 90 degrees of the vertical, so two of them differ by less than
// 180 and need no wrapping.
void forearm_angle(const Vec3& elbow, const Vec3& wrist, const Vec3& side, float& deg, bool& counted) {
    const Vec3 forearm = wrist - elbow;
    Vec3 up{-side.y * side.x, 1 - side.y * side.y, -side.y * side.z};  // the vertical less its part along side
    const float up_len = norm(up);
    up = up_len > 0 ? up * (1.0f / up_len) : Vec3{};
    const float across = dot(forearm, side), along_up = dot(forearm, up);
    const float in = std::sqrt(across * across + along_up * along_up);
    counted = along_up >= 0 && in > 0 && in >= kSwingInPlane * norm(forearm);
    deg = counted ? std::atan2(across, along_up) * kDegreesPerRadian : 0;
}

}  // namespace

void DirectionFeatureTracker::reset(const BodyUnits& units, double fps) {
    assert(fps > 0 && std::isfinite(fps));
    u_ = units;
    fps_ = static_cast<float>(fps);
    turn_window_ = window_for(fps, kTurnWindowS);
    turned_window_ = window_for(fps, kTurnedWindowS);
    travel_window_ = window_for(fps, kTravelWindowS);
    wave_window_ = window_for(fps, kWaveWindowS);
    rise_window_ = window_for(fps, kRiseWindowS);
    velocity_window_ = velocity_window(fps);
    ground_window_ = window_for(fps, kGroundWindowS);
    per_leg_ = 2.0f / (units.femur_l + units.femur_r);
    const int longest = std::max(
        {turn_window_, turned_window_, travel_window_, wave_window_, rise_window_, velocity_window_, ground_window_});
    history_.resize(static_cast<std::size_t>(longest) + 1);
    ring_.reset(longest + 1);
    state_ = 0;
    values_ = {};
    frame_ = 0;
    last_lead_ = 0;
    step_side_ = 0;
    passed_at_ = stepped_at_ = -1;
}

DirectionCode DirectionFeatureTracker::step(const Vec3* p) {
    assert(!history_.empty() && "reset() before step()");
    const int seen = ring_.held();  // frames before this one in the ring (min with a window is exact)
    const auto at = [&](int k) -> Tracked& { return history_[static_cast<std::size_t>(ring_.back(k))]; };
    Tracked& now = at(0);
    // The pelvis's frame: left along the hip axis, forward = left x up, both horizontal.
    const Vec3 hips = p[lhip] - p[rhip];
    const float across = std::sqrt(hips.x * hips.x + hips.z * hips.z);
    const float left_x = across > 0 ? hips.x / across : 0, left_z = across > 0 ? hips.z / across : 0;
    now.root = p[root];
    now.facing_x = -left_z, now.facing_z = left_x;
    // Sideways for the hands: the shoulders' axis, towards the left shoulder.
    const Vec3 shoulders = p[lshoulder] - p[rshoulder];
    const float width = norm(shoulders);
    const Vec3 side = width > 0 ? shoulders * (1.0f / width) : Vec3{};
    now.rwrist_rel = p[rwrist] - p[neck];
    now.lwrist_rel = p[lwrist] - p[neck];
    now.lankle = p[lankle], now.rankle = p[rankle];
    now.lowest_foot = std::min({p[lankle].y, p[ltoes].y, p[rankle].y, p[rtoes].y});
    forearm_angle(p[relbow], p[rwrist], side, now.rforearm_deg, now.rforearm_counted);
    forearm_angle(p[lelbow], p[lwrist], side, now.lforearm_deg, now.lforearm_counted);
    if (seen > 0) {
        const Tracked& before = at(1);
        now.sideways_r = dot(side, now.rwrist_rel - before.rwrist_rel);
        now.sideways_l = dot(side, now.lwrist_rel - before.lwrist_rel);
        now.rforearm_turn =
            now.rforearm_counted && before.rforearm_counted ? now.rforearm_deg - before.rforearm_deg : 0;
        now.lforearm_turn =
            now.lforearm_counted && before.lforearm_counted ? now.lforearm_deg - before.lforearm_deg : 0;
    } else {
        now.sideways_r = now.sideways_l = 0;
        now.rforearm_turn = now.lforearm_turn = 0;
    }

    DirectionValues& v = values_;
    // The signed angle from the facing k frames ago to now, degrees, + to the left.
    const auto turned_over = [&](int k) {
        const Tracked& old = at(k);
        const float s = old.facing_z * now.facing_x - old.facing_x * now.facing_z;
        const float c = old.facing_x * now.facing_x + old.facing_z * now.facing_z;
        return std::atan2(s, c) * kDegreesPerRadian;
    };
    {
        const int k = std::min(seen, turn_window_);
        v.turn_dps = k > 0 ? turned_over(k) * (fps_ / static_cast<float>(k)) : 0;
        v.turned_deg = turned_over(std::min(seen, turned_window_));
    }
    {
        // Travel: the root's trailing-window velocity in the current facing frame.
        const int k = std::min(seen, travel_window_);
        const Vec3 vel = relational::trailing_velocity(now.root, at(k).root, k, fps_);
        const float hl = u_.humerus_r;
        v.forward = (vel.x * now.facing_x + vel.z * now.facing_z) / hl;
        v.leftward = (vel.x * left_x + vel.z * left_z) / hl;
        v.travel_speed = std::sqrt(vel.x * vel.x + vel.z * vel.z) * per_leg_;
    }
    {
        // The gait: the slower ankle's speed, and the feet's lowest point above the trailing
        // ground (the lowest foot point over the window, this frame's included): both feet
        // above it is flight.
        const int k = std::min(seen, velocity_window_);
        const Tracked& old = at(k);
        const float l = norm(relational::trailing_velocity(now.lankle, old.lankle, k, fps_));
        const float r = norm(relational::trailing_velocity(now.rankle, old.rankle, k, fps_));
        v.slower_foot = std::min(l, r) * per_leg_;
        float ground = now.lowest_foot;
        for (int i = 1; i <= std::min(seen, ground_window_); ++i) ground = std::min(ground, at(i).lowest_foot);
        v.feet_above_ground = (now.lowest_foot - ground) * per_leg_;
    }
    {
        // The steps: the feet passing each other along the facing (the lead's sign
        // changing, at the interpolated instant), and a step when the leading foot, kStepSide
        // ahead, is the other one than before.
        const Vec3 feet = p[lankle] - p[rankle];
        const float lead = (feet.x * now.facing_x + feet.z * now.facing_z) * per_leg_;
        const auto frame = static_cast<double>(frame_);
        if (frame_ > 0 && (lead > 0) != (last_lead_ > 0))
            passed_at_ = frame - 1 + static_cast<double>(last_lead_ / (last_lead_ - lead));
        const int side = lead >= kStepSide ? 1 : lead <= -kStepSide ? -1 : 0;
        if (side != 0) {
            if (step_side_ != 0 && side != step_side_ && passed_at_ >= 0) {
                v.step_s = stepped_at_ >= 0 ? (passed_at_ - stepped_at_) / fps_ : 0;
                stepped_at_ = passed_at_;
            }
            step_side_ = side;
        }
        v.lead = lead;
        v.since_step_s = stepped_at_ >= 0 ? (frame - stepped_at_) / fps_ : 0;
        last_lead_ = lead;
        ++frame_;
    }
    v.rhand_over = (p[rwrist].y - p[headtop].y) / u_.humerus_r;
    v.lhand_over = (p[lwrist].y - p[headtop].y) / u_.humerus_l;
    {
        // Waving: each wrist's sideways path over the window (relative to the neck) less its
        // net sideways displacement: what went back and forth. Summed afresh each frame, so
        // that a stream started anywhere agrees with the file.
        const int k = std::min(seen, wave_window_);
        float path_r = 0, net_r = 0, path_l = 0, net_l = 0;
        for (int i = 0; i < k; ++i) {
            const Tracked& t = at(i);
            path_r += std::abs(t.sideways_r), net_r += t.sideways_r;
            path_l += std::abs(t.sideways_l), net_l += t.sideways_l;
        }
        const float per_second = k > 0 ? fps_ / static_cast<float>(k) : 0;
        v.rhand_waving = (path_r - std::abs(net_r)) * per_second / u_.humerus_r;
        v.lhand_waving = (path_l - std::abs(net_l)) * per_second / u_.humerus_l;
        // The forearms' swings, over the same window: the angle's path less its net change.
        float swing_r = 0, turn_r = 0, swing_l = 0, turn_l = 0;
        for (int i = 0; i < k; ++i) {
            const Tracked& t = at(i);
            swing_r += std::abs(t.rforearm_turn), turn_r += t.rforearm_turn;
            swing_l += std::abs(t.lforearm_turn), turn_l += t.lforearm_turn;
        }
        v.rforearm_swing = (swing_r - std::abs(turn_r)) * per_second;
        v.lforearm_swing = (swing_l - std::abs(turn_l)) * per_second;
    }
    {
        // The hand levels and motions: one division per side, then products.
        const float per_r = 1.0f / u_.humerus_r, per_l = 1.0f / u_.humerus_l;
        v.rhand_over_elbow = (p[rwrist].y - p[relbow].y) * per_r;
        v.lhand_over_elbow = (p[lwrist].y - p[lelbow].y) * per_l;
        v.rhand_over_shoulder = (p[rwrist].y - p[rshoulder].y) * per_r;
        v.lhand_over_shoulder = (p[lwrist].y - p[lshoulder].y) * per_l;
        const int k = std::min(seen, rise_window_);
        const Tracked& old = at(k);
        const float per_second = k > 0 ? fps_ / static_cast<float>(k) : 0;
        v.rhand_rise = (now.rwrist_rel.y - old.rwrist_rel.y) * per_second * per_r;
        v.lhand_rise = (now.lwrist_rel.y - old.lwrist_rel.y) * per_second * per_l;
    }
    ring_.advance();

    DirectionCode out = 0;
    DirectionCode& s = state_;
    robust(s, out, 0, v.turn_dps >= kTurnOnDps, v.turn_dps >= kTurnOffDps);
    robust(s, out, 1, v.turn_dps <= -kTurnOnDps, v.turn_dps <= -kTurnOffDps);
    robust(s, out, 2, v.turned_deg >= kTurnedOnDeg, v.turned_deg >= kTurnedOffDeg);
    robust(s, out, 3, v.turned_deg <= -kTurnedOnDeg, v.turned_deg <= -kTurnedOffDeg);
    // Moving one way: fast enough along it, and within a cone about it.
    const float ahead = v.forward, aside = v.leftward;
    const auto moving = [&](int bit, float along, float across) {
        robust(s, out, bit, along >= kTravelOn && std::abs(across) <= kTravelConeOn * along,
               along >= kTravelOff && std::abs(across) <= kTravelConeOff * along);
    };
    moving(4, ahead, aside);
    moving(5, -ahead, aside);
    moving(6, aside, ahead);
    moving(7, -aside, ahead);
    robust(s, out, 8, v.rhand_over >= kAboveHeadOn, v.rhand_over >= kAboveHeadOff);
    robust(s, out, 9, v.lhand_over >= kAboveHeadOn, v.lhand_over >= kAboveHeadOff);
    robust(s, out, 10, v.rhand_waving >= kWaveOn, v.rhand_waving >= kWaveOff);
    robust(s, out, 11, v.lhand_waving >= kWaveOn, v.lhand_waving >= kWaveOff);
    robust(s, out, 12, v.rhand_over_elbow >= kAboveElbowOn, v.rhand_over_elbow >= kAboveElbowOff);
    robust(s, out, 13, v.lhand_over_elbow >= kAboveElbowOn, v.lhand_over_elbow >= kAboveElbowOff);
    robust(s, out, 14, v.rhand_over_shoulder >= kAboveShoulderOn, v.rhand_over_shoulder >= kAboveShoulderOff);
    robust(s, out, 15, v.lhand_over_shoulder >= kAboveShoulderOn, v.lhand_over_shoulder >= kAboveShoulderOff);
    robust(s, out, 16, v.rhand_rise >= kRiseOn, v.rhand_rise >= kRiseOff);
    robust(s, out, 17, v.lhand_rise >= kRiseOn, v.lhand_rise >= kRiseOff);
    robust(s, out, 18, v.rhand_rise <= -kRiseOn, v.rhand_rise <= -kRiseOff);
    robust(s, out, 19, v.lhand_rise <= -kRiseOn, v.lhand_rise <= -kRiseOff);
    robust(s, out, 20, v.travel_speed >= kFastTravelOn, v.travel_speed >= kFastTravelOff);
    robust(s, out, 21, v.slower_foot >= kFootMovingOn, v.slower_foot >= kFootMovingOff);
    robust(s, out, 22, v.feet_above_ground >= kFlightOn, v.feet_above_ground >= kFlightOff);
    if (v.step_s > 0 && v.step_s < kQuickStepS && v.since_step_s < kQuickStepS)
        out |= DirectionCode{1} << kQuickStepBit;
    robust(s, out, kForearmSwingBit, v.rforearm_swing >= kSwingOnDps, v.rforearm_swing >= kSwingOffDps);
    robust(s, out, kForearmSwingBit + 1, v.lforearm_swing >= kSwingOnDps, v.lforearm_swing >= kSwingOffDps);
    return out;
}

}  // namespace kinedex
