// Synthetic humanoid sessions: labelled actions performed by a parametric body.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex::sim {

enum class Action {
    idle,
    walk,
    jog,
    jump,
    hop,
    squat,
    kick_left,
    kick_right,
    punch,
    wave,
    clap,
    arms_raised,
    walk_turn_left,  // walking while the heading turns to the body's left (about 100 degrees)
    walk_turn_right
};
inline constexpr int kActionCount = 14;
const char* action_name(Action a);
bool parse_action(const std::string& name, Action& out);
// The actions of a default session: all but the turning walks, which are performed when
// asked for (adding them would change every seeded session).
std::vector<Action> all_actions();

struct Label {
    Action action;
    int start = 0;  // first frame
    int end = 0;    // exclusive
};

struct SessionSpec {
    std::vector<Action> actions;  // performed in order, each once
    std::uint64_t seed = 1;
    double fps = 120.0;
    double noise_degrees = 0.3;  // sensor noise on every rotation channel
    double idle_between = 0.6;   // seconds of idle between actions
};

struct Session {
    Motion motion;
    std::vector<Label> labels;
};

// A session: the body and the variation (speed, amplitude, timing, size) follow from the seed.
Session make_session(const SessionSpec& spec);

// Actions repeated in shuffled order until `seconds` are filled.
SessionSpec spec_for_duration(const std::vector<Action>& actions, double seconds, std::uint64_t seed);

std::string format_labels(const Session& s);

// For writing a session as ASF/AMC: per skeleton node the CMU/HDM05 name of the ASF bone
// that ends at it (LeftLeg, the knee, ends the femur: "lfemur"), so the ASF table maps it.
std::vector<std::string> asf_bone_names(const Skeleton& sk);  // TSV: action, start, end, start_s, end_s

}  // namespace kinedex::sim
