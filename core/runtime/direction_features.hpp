// Twelve features that tell apart what the 31 and the 39 cannot, being invariant to facing
// and mirror-symmetric by design: which way the body turns (now, and over the last two
// seconds), which way it travels relative to where it faces, and which hand is over the
// head or waving (docs/design.md, "The directional51 set"). Each is relational: invariant
// to position, to facing (a rotation about the vertical) and to body size (thresholds in
// humerus lengths or degrees, per second). Like the other trackers, one incremental step
// serves offline and live computation alike, with causal trailing windows and the
// skeleton's rest-pose units.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/ring_cursor.hpp"

namespace kinedex {

inline constexpr int kDirectionFeatureCount = 12;
// The tracker's twenty features: the twelve, then eight hand levels and hand motions that a
// gesture keeps whatever the style (the gestures20 set, docs/design.md, "The gestures20 set").
inline constexpr int kGestureFeatureCount = 20;
// And three gait features beyond them (bits 20-22): how fast the body travels for its size,
// whether no foot is planted, a flight phase (the gait11 set, docs/design.md, "The gait11
// set"). Then one cadence feature (bit 23): quick steps, the last step shorter than a walk's
// (the gait12 set, docs/design.md, "The gait12 set"). Then two forearm swings (bits 24-25):
// each forearm swinging back and forth across the body, a wave however low the hand (the
// gestures22 set, docs/design.md, "The gestures22 set"). The tracker's features in all:
inline constexpr int kGaitFeatureCount = 3;
inline constexpr int kCadenceFeatureCount = 1;
inline constexpr int kQuickStepBit = kGestureFeatureCount + kGaitFeatureCount;
inline constexpr int kSwingFeatureCount = 2;
inline constexpr int kForearmSwingBit = kQuickStepBit + kCadenceFeatureCount;  // the right's; the left's next
inline constexpr int kTrackerFeatureCount = kForearmSwingBit + kSwingFeatureCount;
// A frame's features, feature d as bit d; the twelve of the 51 are bits 0-11.
using DirectionCode = std::uint32_t;
inline constexpr DirectionCode kDirectionTwelveMask = (DirectionCode{1} << kDirectionFeatureCount) - 1;

inline constexpr std::array<std::string_view, kTrackerFeatureCount> kDirectionFeatureNames = {"turning_left",
                                                                                              "turning_right",
                                                                                              "turned_left",
                                                                                              "turned_right",
                                                                                              "moving_forward",
                                                                                              "moving_backward",
                                                                                              "moving_left",
                                                                                              "moving_right",
                                                                                              "rhand_above_head",
                                                                                              "lhand_above_head",
                                                                                              "rhand_waving",
                                                                                              "lhand_waving",
                                                                                              "rhand_above_elbow",
                                                                                              "lhand_above_elbow",
                                                                                              "rhand_above_shoulder",
                                                                                              "lhand_above_shoulder",
                                                                                              "rhand_rising",
                                                                                              "lhand_rising",
                                                                                              "rhand_lowering",
                                                                                              "lhand_lowering",
                                                                                              "travelling_fast",
                                                                                              "no_foot_planted",
                                                                                              "flight",
                                                                                              "quick_steps",
                                                                                              "rforearm_swinging",
                                                                                              "lforearm_swinging"};

// Left/right exchange, 0-based: feature d becomes kDirectionMirror[d]. Forward and
// backward, the three gait features and quick steps are their own mirror images.
inline constexpr std::array<int, kTrackerFeatureCount> kDirectionMirror = {
    1, 0, 3, 2, 4, 5, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14, 17, 16, 19, 18, 20, 21, 22, 23, 25, 24};

// Windows (seconds) and thresholds (on, off) of the twelve features (docs/design.md).
inline constexpr double kTurnWindowS = 1.0;                    // turning: the facing's change over this
inline constexpr float kTurnOnDps = 30, kTurnOffDps = 20;      // degrees per second
inline constexpr double kTurnedWindowS = 2.0;                  // turned: the facing's change over this
inline constexpr float kTurnedOnDeg = 45, kTurnedOffDeg = 30;  // degrees
inline constexpr double kTravelWindowS = 0.5;                  // moving: the root's displacement over this
inline constexpr float kTravelOn = 1.0f, kTravelOff = 0.75f;   // hl(R) per second
// Moving in a direction: within 45 degrees of it (on), within 60 (off): the other
// component at most tan(45) = 1 (on), tan(60) (off) times this one.
inline constexpr float kTravelConeOn = 1.0f, kTravelConeOff = 1.7320508f;
inline constexpr float kAboveHeadOn = 0.0f, kAboveHeadOff = -0.25f;  // wrist above the head top, in hl
inline constexpr double kWaveWindowS = 0.8;                          // waving: back-and-forth sideways travel over this
inline constexpr float kWaveOn = 1.0f, kWaveOff = 0.75f;             // hl per second
// The hand levels: wrist height (world y) above the elbow, above the shoulder, in its humerus.
inline constexpr float kAboveElbowOn = 0.25f, kAboveElbowOff = 0.1f;
inline constexpr float kAboveShoulderOn = 0.0f, kAboveShoulderOff = -0.2f;
inline constexpr double kRiseWindowS = 0.25;             // rising, lowering: the wrist's height change over this
inline constexpr float kRiseOn = 0.8f, kRiseOff = 0.5f;  // relative to the neck, hl per second

// The gait features, in the mean femur length fl of the two legs: travelling fast, the
// root's horizontal speed over the travel window, about where people change from walking to
// running (a Froude number v^2 / (g leg) of 0.5, docs/design.md);
inline constexpr float kFastTravelOn = 4.5f, kFastTravelOff = 4.0f;  // fl per second
// no foot planted, the slower ankle's speed over the 100 ms velocity window (a planted
// foot's ankle is nearly still, so walking, which always has one, keeps it off);
inline constexpr float kFootMovingOn = 1.5f, kFootMovingOff = 1.2f;  // fl per second
// flight, the lowest point of both feet (ankles and toes) above the ground: the lowest any
// foot point was over the trailing ground window (so a floor at any height serves).
inline constexpr double kGroundWindowS = 1.0;
inline constexpr float kFlightOn = 0.1f, kFlightOff = 0.05f;  // fl
// Quick steps: a step is the leading foot (the ankle farther forward along the facing)
// changing sides, a side counting once that foot is kStepSide ahead (the dead band is the
// feature's hysteresis: the step's time, and so the feature, changes once a step); its time
// is the instant the feet passed each other (between frames, interpolated). On while the
// last step took less than kQuickStepS and the step under way has not lasted that long:
// walking's steps take 0.5 s or more, running's less, a shuffling run's as well
// (docs/design.md, "The gait12 set").
inline constexpr float kStepSide = 0.1f;     // fl
inline constexpr double kQuickStepS = 0.45;  // seconds
// Forearm swings: the forearm's angle (elbow to wrist) in the plane of the shoulders' axis
// and the vertical, its path over the waving window less its net change, per second: what
// swung back and forth across the body, whatever the hand's height or the wrist's reach
// (docs/design.md, "The gestures22 set"). A change counts only while the forearm is raised
// in that plane (the wrist above the elbow: a hanging forearm swings with every step) and
// lies in it at least kSwingInPlane of its length (pointing ahead, its angle there means
// nothing). 20 degrees a second is 16 degrees back and forth within the window; a wave
// sweeps tens of degrees one to three times a second.
inline constexpr float kSwingOnDps = 20, kSwingOffDps = 15;  // degrees per second
inline constexpr float kSwingInPlane = 0.5f;                 // of the forearm's length

// The quantities the features threshold, for one frame (for tests and calibration).
struct DirectionValues {
    float turn_dps = 0;                    // the facing's rotation rate, + to the left
    float turned_deg = 0;                  // the facing's rotation over the turned window, + to the left
    float forward = 0, leftward = 0;       // the root's velocity in the facing frame, hl(R)/s
    float rhand_over = 0, lhand_over = 0;  // wrist height above the head top, in its humerus
    // Back-and-forth sideways speed of each wrist relative to the neck, in its humerus per
    // second: the sideways path over the window less its net sideways displacement.
    float rhand_waving = 0, lhand_waving = 0;
    float rhand_over_elbow = 0, lhand_over_elbow = 0;        // wrist height above the elbow, in its humerus
    float rhand_over_shoulder = 0, lhand_over_shoulder = 0;  // wrist height above the shoulder, in its humerus
    float rhand_rise = 0,
          lhand_rise = 0;         // (wrist - neck)'s height change over the rise window, its humerus per second
    float travel_speed = 0;       // the root's horizontal speed over the travel window, fl/s
    float slower_foot = 0;        // the slower ankle's speed over the velocity window, fl/s
    float feet_above_ground = 0;  // the lowest foot point above the trailing ground, fl
    float lead = 0;               // the left ankle ahead of the right along the facing, fl
    double step_s = 0;            // the last step's duration, seconds (0: fewer than two steps yet)
    double since_step_s = 0;      // seconds since the last step (0: no step yet)
    float rforearm_swing = 0, lforearm_swing = 0;  // each forearm's back-and-forth swing, degrees per second
};

class DirectionFeatureTracker {
public:
    DirectionFeatureTracker() = default;
    DirectionFeatureTracker(const BodyUnits& units, double fps) { reset(units, fps); }
    void reset(const BodyUnits& units, double fps);
    // Features of the next frame; no allocation.
    DirectionCode step(const Vec3* joints);
    // The values behind the last step's features.
    const DirectionValues& values() const { return values_; }

private:
    struct Tracked {
        Vec3 root;
        float facing_x = 0, facing_z = 0;      // the pelvis's horizontal forward direction, unit (or 0)
        float sideways_r = 0, sideways_l = 0;  // sideways displacement of each wrist since the frame before
        Vec3 rwrist_rel, lwrist_rel;           // wrist - neck
        Vec3 lankle, rankle;
        float lowest_foot = 0;  // the lowest of the ankles' and toes' heights
        // Each forearm's angle across the body (degrees) and its change since the frame
        // before (0 unless both frames' angles count, or without a frame before).
        float rforearm_deg = 0, lforearm_deg = 0, rforearm_turn = 0, lforearm_turn = 0;
        bool rforearm_counted = false, lforearm_counted = false;
    };

    BodyUnits u_;
    float fps_ = 120;
    int turn_window_ = 120, turned_window_ = 240, travel_window_ = 60, wave_window_ = 96, rise_window_ = 30;
    int velocity_window_ = 12, ground_window_ = 120;
    float per_leg_ = 1;  // 1 / the mean femur length
    // The trailing frames, sized at reset() to the longest window + 1 at the rate (no
    // allocation per frame), so that every window covers its seconds at any rate.
    std::vector<Tracked> history_;
    RingCursor ring_;
    DirectionValues values_;
    DirectionCode state_ = 0;  // hysteresis state
    // The steps (kept across frames, not in the ring): the frame number, the last frame's
    // lead, the side of the leading foot (+1 left, -1 right, 0 not yet), when the feet last
    // passed each other and when the last step was (frames, -1: not yet).
    std::int64_t frame_ = 0;
    float last_lead_ = 0;
    int step_side_ = 0;
    double passed_at_ = -1, stepped_at_ = -1;
};

}  // namespace kinedex
