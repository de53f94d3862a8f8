#include "kinedex/sim/humanoid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "kinedex/core/runtime/kinematics.hpp"

namespace kinedex::sim {
namespace {

constexpr double kPi = std::numbers::pi;

const char* const kActionNames[kActionCount] = {
    "idle",       "walk",  "jog",  "jump", "hop",         "squat",          "kick_left",
    "kick_right", "punch", "wave", "clap", "arms_raised", "walk_turn_left", "walk_turn_right"};
// The actions of a default session (all_actions): the first ones.
constexpr int kSessionActionCount = 12;

// The body's joints, in skeleton order.
enum J : int {
    hips,
    spine,
    chest_j,
    neck_j,
    head_j,
    lclav,
    larm,
    lfore,
    lhand,
    rclav,
    rarm,
    rfore,
    rhand,
    lupleg,
    lleg,
    lfoot,
    ltoe,
    rupleg,
    rleg,
    rfoot,
    rtoe,
    kBodyJoints
};

struct Body {
    Skeleton skeleton;
    int joint_node[kBodyJoints];  // node index of each body joint
};

// Joint angles of one frame, degrees, about the joint's X, Y and Z axes.
struct Pose {
    double angle[kBodyJoints][3] = {};
    double flight = 0;   // root lift above ground contact, metres
    double forward = 0;  // forward speed, metres per second
    double turn = 0;     // heading change, degrees per second, + towards the body's left
};

Body make_body(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> size(0.85, 1.15), prop(0.95, 1.05);
    const double s = size(rng), arm = s * prop(rng), leg = s * prop(rng);
    Body b;
    Skeleton& sk = b.skeleton;
    int channel = 0;
    auto add = [&](const char* name, int parent, Eigen::Vector3d offset, bool arm_order) {
        SkeletonNode n;
        n.name = name;
        n.parent = parent < 0 ? -1 : b.joint_node[parent];
        n.offset = offset;
        n.first_channel = channel;
        if (parent < 0) {
            for (int a = 0; a < 3; ++a) n.translation[a] = channel++;
        }
        // Legs and spine rotate Z X Y (BVH convention); arms Y X Z, so that a raised or
        // forward arm can still swing about the vertical (clapping).
        const Axis order_leg[3] = {Axis::z, Axis::x, Axis::y}, order_arm[3] = {Axis::y, Axis::x, Axis::z};
        for (Axis a : arm_order ? order_arm : order_leg) n.rotation.push_back({a, channel++});
        n.channel_count = channel - n.first_channel;
        sk.nodes.push_back(n);
        return static_cast<int>(sk.nodes.size()) - 1;
    };
    auto end_site = [&](int parent, Eigen::Vector3d offset) {
        SkeletonNode n;
        n.name = sk.nodes[b.joint_node[parent]].name + "_end";
        n.parent = b.joint_node[parent];
        n.offset = offset;
        n.end_site = true;
        sk.nodes.push_back(n);
    };
    using V = Eigen::Vector3d;
    b.joint_node[hips] = add("Hips", -1, V(0, 0, 0), false);
    b.joint_node[spine] = add("Spine", hips, V(0, 0.10 * s, 0), false);
    b.joint_node[chest_j] = add("Chest", spine, V(0, 0.15 * s, 0), false);
    b.joint_node[neck_j] = add("Neck", chest_j, V(0, 0.22 * s, 0), false);
    b.joint_node[head_j] = add("Head", neck_j, V(0, 0.10 * s, 0), false);
    end_site(head_j, V(0, 0.18 * s, 0));
    for (int side = 0; side < 2; ++side) {
        const double x = side == 0 ? 1 : -1;  // left is +X, the body faces +Z
        const char* names[4][2] = {{"LeftShoulder", "RightShoulder"},
                                   {"LeftArm", "RightArm"},
                                   {"LeftForeArm", "RightForeArm"},
                                   {"LeftHand", "RightHand"}};
        const J js[4] = {side == 0 ? lclav : rclav, side == 0 ? larm : rarm, side == 0 ? lfore : rfore,
                         side == 0 ? lhand : rhand};
        b.joint_node[js[0]] = add(names[0][side], chest_j, V(0.03 * x * s, 0.19 * s, 0), true);
        b.joint_node[js[1]] = add(names[1][side], js[0], V(0.15 * x * s, 0, 0), true);
        b.joint_node[js[2]] = add(names[2][side], js[1], V(0, -0.29 * arm, 0), true);
        b.joint_node[js[3]] = add(names[3][side], js[2], V(0, -0.26 * arm, 0), true);
        end_site(js[3], V(0, -0.18 * arm, 0));
    }
    for (int side = 0; side < 2; ++side) {
        const double x = side == 0 ? 1 : -1;
        const char* names[4][2] = {{"LeftUpLeg", "RightUpLeg"},
                                   {"LeftLeg", "RightLeg"},
                                   {"LeftFoot", "RightFoot"},
                                   {"LeftToeBase", "RightToeBase"}};
        const J js[4] = {side == 0 ? lupleg : rupleg, side == 0 ? lleg : rleg, side == 0 ? lfoot : rfoot,
                         side == 0 ? ltoe : rtoe};
        b.joint_node[js[0]] = add(names[0][side], hips, V(0.09 * x * s, -0.05 * s, 0), false);
        b.joint_node[js[1]] = add(names[1][side], js[0], V(0, -0.43 * leg, 0), false);
        b.joint_node[js[2]] = add(names[2][side], js[1], V(0, -0.42 * leg, 0), false);
        b.joint_node[js[3]] = add(names[3][side], js[2], V(0, -0.06 * s, 0.13 * s), false);
        end_site(js[3], V(0, 0, 0.06 * s));
    }
    sk.channel_count = channel;
    return b;
}

double smooth(double u) {
    return u <= 0 ? 0 : u >= 1 ? 1 : u * u * (3 - 2 * u);
}
// 0 -> 1 -> 0 over [0, 1] with flat ends: how far into the action the body is.
double envelope(double u, double ramp = 0.2) {
    return smooth(u / ramp) * smooth((1 - u) / ramp);
}
// A bump centred at c with half-width w.
double bump(double u, double c, double w) {
    double d = std::abs(u - c) / w;
    return d >= 1 ? 0 : 0.5 * (1 + std::cos(kPi * d));
}

struct Variation {
    double speed = 1, amplitude = 1;
};

// Nominal duration of one performance, seconds.
double duration(Action a) {
    switch (a) {
        case Action::idle:
            return 1.0;
        case Action::walk:
        case Action::walk_turn_left:
        case Action::walk_turn_right:
            return 2.4;
        case Action::jog:
            return 2.1;
        case Action::jump:
            return 1.4;
        case Action::hop:
            return 1.8;
        case Action::squat:
            return 1.6;
        case Action::kick_left:
        case Action::kick_right:
            return 1.2;
        case Action::punch:
            return 0.9;
        case Action::wave:
            return 2.0;
        case Action::clap:
            return 1.8;
        case Action::arms_raised:
            return 1.6;
    }
    return 1.0;
}

// The pose at progress u in [0, 1] of an action; t is seconds since the action began.
void pose_of(Action a, double u, double t, const Variation& v, Pose& p) {
    const double e = envelope(u), amp = v.amplitude;
    auto& A = p.angle;
    // Arms hang slightly away from the body at rest.
    A[larm][2] = 8;
    A[rarm][2] = -8;
    A[lfore][0] = A[rfore][0] = -10;
    switch (a) {
        case Action::idle:
            A[spine][0] = 2 * std::sin(2 * kPi * t * 0.5);
            break;
        case Action::walk:
        case Action::walk_turn_left:
        case Action::walk_turn_right:
        case Action::jog: {
            const bool jog = a == Action::jog;
            // Turning walks: the heading turns at up to 50 degrees a second, about 100 in all.
            if (a == Action::walk_turn_left) p.turn = 50 * e;
            if (a == Action::walk_turn_right) p.turn = -50 * e;
            const double period = (jog ? 0.7 : 1.1) / v.speed;
            const double ph = 2 * kPi * t / period;
            const double hip_amp = (jog ? 35 : 24) * amp * e, knee_amp = (jog ? 70 : 45) * amp * e;
            A[lupleg][0] = -hip_amp * std::sin(ph);
            A[rupleg][0] = hip_amp * std::sin(ph);
            A[lleg][0] = 5 + knee_amp * std::max(0.0, std::sin(ph + 0.6 * kPi));
            A[rleg][0] = 5 + knee_amp * std::max(0.0, std::sin(ph + 1.6 * kPi));
            A[larm][0] = (jog ? 30 : 18) * amp * e * std::sin(ph);
            A[rarm][0] = -(jog ? 30 : 18) * amp * e * std::sin(ph);
            A[lfore][0] = A[rfore][0] = -10 - (jog ? 75 : 10) * e;
            A[spine][0] = (jog ? 8 : 3) * e;
            p.forward = (jog ? 2.8 : 1.3) * v.speed * amp * e;
            if (jog) p.flight = 0.04 * e * std::max(0.0, std::sin(2 * ph));
            break;
        }
        case Action::squat: {
            const double d = amp * bump(u, 0.5, 0.42);
            A[lupleg][0] = A[rupleg][0] = -105 * d;
            A[lleg][0] = A[rleg][0] = 120 * d;
            A[lfoot][0] = A[rfoot][0] = -25 * d;
            A[spine][0] = 25 * d;
            A[larm][0] = A[rarm][0] = -80 * d;
            break;
        }
        case Action::jump:
        case Action::hop: {
            const bool jump = a == Action::jump;
            const int hops = jump ? 1 : 3;
            const double k = u * hops, w = k - std::floor(k);  // progress within one hop
            const double crouch = (jump ? 75 : 30) * amp * (bump(w, 0.25, 0.2) + bump(w, 0.85, 0.15)) * e;
            A[lupleg][0] = A[rupleg][0] = -0.8 * crouch;
            A[lleg][0] = A[rleg][0] = 1.4 * crouch;
            A[lfoot][0] = A[rfoot][0] = -0.5 * crouch;
            p.flight = (jump ? 0.35 : 0.12) * amp * bump(w, 0.57, 0.17) * e;
            if (jump)
                A[larm][0] = A[rarm][0] = -150 * bump(w, 0.55, 0.3) * e;
            else
                A[lfore][0] = A[rfore][0] = -60 * e;
            break;
        }
        case Action::kick_left:
        case Action::kick_right: {
            const bool left = a == Action::kick_left;
            const J hip = left ? lupleg : rupleg, knee = left ? lleg : rleg;
            const double lift = amp * bump(u, 0.5, 0.4);
            A[hip][0] = -95 * lift;
            A[knee][0] = 95 * bump(u, 0.33, 0.2) + 90 * bump(u, 0.72, 0.2);
            A[left ? lfoot : rfoot][0] = 20 * lift;
            A[spine][0] = -10 * lift;
            A[larm][2] = 8 + 25 * lift;
            A[rarm][2] = -8 - 25 * lift;
            break;
        }
        case Action::punch: {
            const double guard = e;
            const double strike = amp * bump(u, 0.5, 0.22);
            A[rarm][0] = -45 * guard - 45 * strike;
            A[rfore][0] = -10 - 110 * guard * (1 - strike);
            A[larm][0] = -45 * guard;
            A[lfore][0] = -10 - 110 * guard;
            A[spine][1] = 15 * strike;
            break;
        }
        case Action::wave: {
            A[rarm][2] = -8 - 150 * e * amp;
            A[rfore][2] = 35 * e * std::sin(2 * kPi * 1.6 * v.speed * t);
            A[rfore][0] = -10 - 20 * e;
            break;
        }
        case Action::clap: {
            // Arms forward, then swung together about the vertical three times.
            const double together = 0.5 * (1 - std::cos(2 * kPi * 3 * u));
            A[larm][0] = A[rarm][0] = -80 * e;
            A[larm][1] = (20 - 50 * together) * e;
            A[rarm][1] = -(20 - 50 * together) * e;
            A[lfore][0] = A[rfore][0] = -10 - 15 * e;
            break;
        }
        case Action::arms_raised:
            A[larm][2] = 8 + 160 * e * amp;
            A[rarm][2] = -8 - 160 * e * amp;
            break;
    }
}

}  // namespace

const char* action_name(Action a) {
    return kActionNames[static_cast<int>(a)];
}

bool parse_action(const std::string& name, Action& out) {
    for (int i = 0; i < kActionCount; ++i)
        if (name == kActionNames[i]) {
            out = static_cast<Action>(i);
            return true;
        }
    return false;
}

std::vector<Action> all_actions() {
    std::vector<Action> v;
    for (int i = 0; i < kSessionActionCount; ++i) v.push_back(static_cast<Action>(i));
    return v;
}

Session make_session(const SessionSpec& spec) {
    std::mt19937_64 rng(spec.seed);
    Body body = make_body(rng);
    Session s;
    Motion& m = s.motion;
    m.path = fmt::format("sim:seed={}", spec.seed);
    m.skeleton = body.skeleton;
    m.fps = spec.fps;
    const int nc = m.skeleton.channel_count;

    std::uniform_real_distribution<double> speed(0.8, 1.25), amplitude(0.85, 1.15), idle(0.7, 1.3),
        heading_change(-60, 60);
    std::normal_distribution<double> noise(0.0, spec.noise_degrees);

    // Plan: idle, then each action followed by idle, with the heading changing while idle.
    struct Step {
        Action action;
        double seconds;
        Variation var;
        bool labelled;
    };
    std::vector<Step> plan{{Action::idle, spec.idle_between * idle(rng), {}, false}};
    for (Action a : spec.actions) {
        Variation v{speed(rng), amplitude(rng)};
        plan.push_back({a, duration(a) / v.speed, v, true});
        plan.push_back({Action::idle, spec.idle_between * idle(rng), {}, false});
    }

    double x = 0, z = 0, heading = heading_change(rng) * kPi / 180 * 3;
    std::vector<Eigen::Vector3d> positions;
    const int foot_nodes[6] = {body.joint_node[lfoot], body.joint_node[rfoot],    body.joint_node[ltoe],
                               body.joint_node[rtoe],  body.joint_node[ltoe] + 1, body.joint_node[rtoe] + 1};
    for (const Step& st : plan) {
        const int n = std::max(1, static_cast<int>(std::lround(st.seconds * spec.fps)));
        const int start = m.frames;
        if (!st.labelled) heading += heading_change(rng) * kPi / 180;
        for (int i = 0; i < n; ++i) {
            const double u = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0, t = i / spec.fps;
            Pose p;
            pose_of(st.action, u, t, st.var, p);
            heading += p.turn * kPi / 180 / spec.fps;
            x += std::sin(heading) * p.forward / spec.fps;
            z += std::cos(heading) * p.forward / spec.fps;
            m.channels.resize(m.channels.size() + nc, 0.0f);
            float* row = m.channels.data() + m.channels.size() - nc;
            for (int j = 0; j < kBodyJoints; ++j) {
                const SkeletonNode& node = m.skeleton.nodes[body.joint_node[j]];
                double extra_yaw = j == hips ? heading * 180 / kPi : 0;
                for (const auto& r : node.rotation) {
                    const int axis = static_cast<int>(r.axis);
                    double deg = p.angle[j][axis] + (axis == 1 ? extra_yaw : 0) + noise(rng);
                    row[r.channel] = static_cast<float>(deg * kPi / 180);
                }
            }
            // Stand on the ground: lift the root until the lowest foot point touches y = 0.
            row[0] = static_cast<float>(x);
            row[1] = 0;
            row[2] = static_cast<float>(z);
            node_positions(m.skeleton, row, positions);
            double lowest = 1e9;
            for (int fnode : foot_nodes) lowest = std::min(lowest, positions[fnode].y());
            row[1] = static_cast<float>(-lowest + p.flight);
            ++m.frames;
        }
        if (st.labelled) s.labels.push_back({st.action, start, m.frames});
    }
    return s;
}

SessionSpec spec_for_duration(const std::vector<Action>& actions, double seconds, std::uint64_t seed) {
    SessionSpec spec;
    spec.seed = seed;
    std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
    double total = 0;
    while (total < seconds && !actions.empty()) {
        std::vector<Action> round = actions;
        std::shuffle(round.begin(), round.end(), rng);
        for (Action a : round) {
            if (total >= seconds) break;
            spec.actions.push_back(a);
            total += duration(a) + spec.idle_between;
        }
    }
    return spec;
}

std::vector<std::string> asf_bone_names(const Skeleton& sk) {
    static const std::pair<const char*, const char*> kNames[] = {{"Hips", "root"},
                                                                 {"Spine", "lowerback"},
                                                                 {"Chest", "upperback"},
                                                                 {"Neck", "thorax"},
                                                                 {"Head", "upperneck"},
                                                                 {"Head_end", "head"},
                                                                 {"LeftShoulder", "lclavjoint"},
                                                                 {"LeftArm", "lclavicle"},
                                                                 {"LeftForeArm", "lhumerus"},
                                                                 {"LeftHand", "lwrist"},
                                                                 {"LeftHand_end", "lfingers"},
                                                                 {"RightShoulder", "rclavjoint"},
                                                                 {"RightArm", "rclavicle"},
                                                                 {"RightForeArm", "rhumerus"},
                                                                 {"RightHand", "rwrist"},
                                                                 {"RightHand_end", "rfingers"},
                                                                 {"LeftUpLeg", "lhipjoint"},
                                                                 {"LeftLeg", "lfemur"},
                                                                 {"LeftFoot", "ltibia"},
                                                                 {"LeftToeBase", "lfoot"},
                                                                 {"LeftToeBase_end", "ltoes"},
                                                                 {"RightUpLeg", "rhipjoint"},
                                                                 {"RightLeg", "rfemur"},
                                                                 {"RightFoot", "rtibia"},
                                                                 {"RightToeBase", "rfoot"},
                                                                 {"RightToeBase_end", "rtoes"}};
    std::vector<std::string> out;
    for (const auto& n : sk.nodes) {
        std::string name = n.name;
        for (const auto& [bvh, asf] : kNames)
            if (n.name == bvh) name = asf;
        out.push_back(name);
    }
    return out;
}

std::string format_labels(const Session& s) {
    std::string out = "action\tstart\tend\tstart_s\tend_s\n";
    for (const Label& l : s.labels)
        out += fmt::format("{}\t{}\t{}\t{:.3f}\t{:.3f}\n", action_name(l.action), l.start, l.end,
                           l.start / s.motion.fps, l.end / s.motion.fps);
    return out;
}

}  // namespace kinedex::sim
