#include "kinedex/core/offline/rig_map.hpp"

#include <functional>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/text.hpp"

namespace kinedex {
namespace {

bool contains(const std::string& s, std::string_view part) {
    return s.find(part) != std::string::npos;
}

bool starts_with_any(std::string_view s, std::initializer_list<std::string_view> words) {
    for (auto w : words)
        if (s.substr(0, w.size()) == w) return true;
    return false;
}

std::string alnum_only(std::string_view s) {
    std::string out;
    for (char c : s)
        if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')) out += c;
    return out;
}

bool erase_word(std::string& s, std::string_view w) {
    auto p = s.find(w);
    if (p == std::string::npos) return false;
    s.erase(p, w.size());
    return true;
}

}  // namespace

NameParts split_joint_name(const std::string& name) {
    std::string raw = name;
    auto ns = raw.find_last_of(":|");
    if (ns != std::string::npos) raw = raw.substr(ns + 1);
    std::string lw = lower(raw);
    NameParts out;
    if (erase_word(lw, "left"))
        out.side = 'L';
    else if (erase_word(lw, "right"))
        out.side = 'R';
    else if (lw.size() > 2 && (lw[lw.size() - 2] == '.' || lw[lw.size() - 2] == '_' || lw[lw.size() - 2] == '-') &&
             (lw.back() == 'l' || lw.back() == 'r')) {
        out.side = lw.back() == 'l' ? 'L' : 'R';
        lw.resize(lw.size() - 2);
    } else if (lw.size() > 2 && (lw[0] == 'l' || lw[0] == 'r') && lw[1] == '_') {
        out.side = lw[0] == 'l' ? 'L' : 'R';
        lw = lw.substr(2);
    } else if (raw.size() > 1 && (lw[0] == 'l' || lw[0] == 'r')) {
        // "LHipJoint", "lThigh": a capital after the side letter; all lower-case ("lfemur",
        // "rshldr"): the rest must be a body part, so that "lowerback" and "root" stay unsided.
        bool capital = raw[1] >= 'A' && raw[1] <= 'Z';
        bool part = starts_with_any(std::string_view(lw).substr(1),
                                    {"hip",      "thigh", "shin",    "foot",    "toe",   "collar", "clav",    "shldr",
                                     "shoulder", "arm",   "forearm", "elbow",   "wrist", "hand",   "finger",  "thumb",
                                     "index",    "mid",   "ring",    "pinky",   "femur", "tibia",  "humerus", "radius",
                                     "knee",     "ankle", "leg",     "buttock", "uparm", "upleg",  "eye"});
        if (capital || part) {
            out.side = lw[0] == 'l' ? 'L' : 'R';
            lw = lw.substr(1);
        }
    }
    out.base = alnum_only(lw);
    return out;
}

namespace {

// "upperleg01" -> "upperleg", "uplegpart2" -> "upleg": the bone a numbered part belongs to;
// "" when the name carries no part number.
std::string numbered_part_stem(const std::string& base) {
    std::string s = base;
    std::size_t digits = 0;
    while (!s.empty() && s.back() >= '0' && s.back() <= '9') s.pop_back(), ++digits;
    if (digits == 0) return "";
    if (s.size() > 4 && s.substr(s.size() - 4) == "part") s.resize(s.size() - 4);
    return s;
}

const char* kAsfBones[kJointCount] = {"root",      "lhipjoint", "lfemur",    "ltibia",    "ltoes",     "rhipjoint",
                                      "rfemur",    "rtibia",    "rtoes",     "lowerback", "upperback", "thorax",
                                      "upperneck", "head",      "thorax",    "lclavicle", "lhumerus",  "lwrist",
                                      "lfingers",  "thorax",    "rclavicle", "rhumerus",  "rwrist",    "rfingers"};

struct RigContext {
    const Skeleton& sk;
    std::vector<NameParts> parts;
    std::vector<std::string> stems;     // the bone a numbered part belongs to, "" for none
    std::vector<Eigen::Vector3d> rest;  // rest-pose origins, for zero-length bones
    std::vector<int> depth;
    std::vector<std::vector<int>> children;

    explicit RigContext(const Skeleton& s) : sk(s) {
        const auto n = s.nodes.size();
        rest.resize(n);
        depth.resize(n);
        children.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            parts.push_back(split_joint_name(s.nodes[i].name));
            stems.push_back(numbered_part_stem(parts.back().base));
            int p = s.nodes[i].parent;
            rest[i] = p < 0 ? s.nodes[i].offset : rest[p] + s.nodes[i].offset;
            depth[i] = p < 0 ? 0 : depth[p] + 1;
            if (p >= 0) children[p].push_back(static_cast<int>(i));
        }
    }
    bool is_end(int i) const { return sk.nodes[i].end_site; }

    // The shallowest joint matching `pred`, or -1.
    int shallowest(const std::function<bool(int)>& pred) const {
        int best = -1;
        for (int i = 0; i < static_cast<int>(parts.size()); ++i)
            if (!is_end(i) && pred(i) && (best < 0 || depth[i] < depth[best])) best = i;
        return best;
    }
    // The next ancestor that is a real joint at a different place (skips twist, roll and
    // share helpers and zero-length bones, which several exporters insert).
    int up(int j) const {
        if (j < 0) return -1;
        for (int a = sk.nodes[j].parent; a >= 0; a = sk.nodes[a].parent) {
            const auto& b = parts[a].base;
            if (contains(b, "twist") || contains(b, "roll") || contains(b, "share")) continue;
            if ((rest[a] - rest[j]).norm() < 1e-9) continue;
            return a;
        }
        return -1;
    }
    // The limb joint above j: the next ancestor, and where a bone comes in numbered parts
    // (MakeHuman's lowerleg01/lowerleg02, "part1"/"part2") its top part, whose origin is
    // where the limb bends. Walking one part at a time put each joint a segment too low
    // (the hip on the first shin segment, the knee on the second).
    int up_bone(int j) const {
        int a = up(j);
        while (a >= 0) {
            const int above = up(a);
            if (above < 0 || stems[above].empty() || stems[above] != stems[a]) break;
            a = above;
        }
        return a;
    }
    // Follows first children down to a leaf (an end site where the chain has one).
    int leaf(int j) const {
        while (!children[j].empty()) j = children[j].front();
        return j;
    }
    // The deepest joint both a and b hang from (or are).
    int common_ancestor(int a, int b) const {
        for (int x = a; x >= 0; x = sk.nodes[x].parent)
            if (under(b, x)) return x;
        return -1;
    }
    bool under(int j, int ancestor) const {
        for (int a = j; a >= 0; a = sk.nodes[a].parent)
            if (a == ancestor) return true;
        return false;
    }
};

bool is_finger_word(const std::string& b) {
    for (auto w : {"thumb", "index", "middle", "mid", "ring", "pinky", "finger", "inhand", "carpal"})
        if (contains(b, w)) return true;
    return false;
}

}  // namespace

RigMap map_rig(const Skeleton& sk, const std::string& path, RigReport* report) {
    RigMap map;
    map.node.fill(-1);
    RigReport local;
    RigReport& r = report ? *report : local;
    auto why = [&r](Joint j, std::string text) { r.why[j] = std::move(text); };
    const bool asf = !sk.nodes.empty() && sk.nodes[0].bone_end;
    if (asf) {
        for (std::size_t j = 0; j < kJointCount; ++j) {
            map.node[j] = sk.find(kAsfBones[j]);
            r.why[j] = std::string("the ASF bone table (spec 2.2): the end of ") + kAsfBones[j];
        }
    } else if (!sk.nodes.empty()) {
        RigContext rc(sk);
        map.node[root] = 0;
        why(root, "the file's root");
        for (char side : {'L', 'R'}) {
            const bool left = side == 'L';
            auto sided = [&](int i) { return rc.parts[i].side == side; };
            int wrist = rc.shallowest([&](int i) { return sided(i) && contains(rc.parts[i].base, "wrist"); });
            if (wrist < 0)
                wrist = rc.shallowest([&](int i) {
                    const auto& b = rc.parts[i].base;
                    return sided(i) && contains(b, "hand") && !is_finger_word(b);
                });
            int elbow = rc.up_bone(wrist), shoulder = rc.up_bone(elbow);
            int clavicle = shoulder >= 0 && rc.up(shoulder) >= 0 && sided(rc.up(shoulder)) ? rc.up(shoulder) : shoulder;
            int fingers = -1;
            if (wrist >= 0) {
                for (auto word : {"middle", "mid", "finger", "index", "hand"}) {
                    int f = rc.shallowest(
                        [&](int i) { return i != wrist && rc.under(i, wrist) && contains(rc.parts[i].base, word); });
                    if (f >= 0) {
                        fingers = rc.leaf(f);
                        break;
                    }
                }
                if (fingers < 0 && !rc.children[wrist].empty()) fingers = rc.leaf(wrist);
            }
            int ankle = rc.shallowest([&](int i) { return sided(i) && contains(rc.parts[i].base, "ankle"); });
            if (ankle < 0)
                ankle = rc.shallowest([&](int i) {
                    const auto& b = rc.parts[i].base;
                    return sided(i) && contains(b, "foot") && !contains(b, "forefoot") && !contains(b, "toe");
                });
            int knee = rc.up_bone(ankle), hip = rc.up_bone(knee);
            int toes = -1;
            if (ankle >= 0 && !rc.children[ankle].empty()) {
                int t = rc.children[ankle].front();
                for (int c : rc.children[ankle])
                    if (!rc.is_end(c)) {
                        t = c;
                        break;
                    }
                toes = rc.leaf(t);
            }
            map.node[left ? lwrist : rwrist] = wrist;
            map.node[left ? lelbow : relbow] = elbow;
            map.node[left ? lshoulder : rshoulder] = shoulder;
            map.node[left ? lclavicle : rclavicle] = clavicle;
            map.node[left ? lfingers : rfingers] = fingers;
            map.node[left ? lankle : rankle] = ankle;
            map.node[left ? lknee : rknee] = knee;
            map.node[left ? lhip : rhip] = hip;
            map.node[left ? ltoes : rtoes] = toes;
            auto parts_note = [&](int lower) {
                return rc.up(lower) != rc.up_bone(lower) ? " (its numbered parts taken as one bone)" : "";
            };
            const std::string s = left ? "left" : "right";
            why(left ? lwrist : rwrist, "named " + s + " wrist or hand");
            why(left ? lelbow : relbow, "the limb joint above the wrist" + std::string(parts_note(wrist)));
            why(left ? lshoulder : rshoulder, "the limb joint above the elbow" + std::string(parts_note(elbow)));
            why(left ? lclavicle : rclavicle, clavicle == shoulder ? "the shoulder (no " + s + " joint above it)"
                                                                   : "the " + s + " joint above the shoulder");
            why(left ? lfingers : rfingers, "the chain's end below the wrist");
            why(left ? lankle : rankle, "named " + s + " ankle or foot");
            why(left ? lknee : rknee, "the limb joint above the ankle" + std::string(parts_note(ankle)));
            why(left ? lhip : rhip, "the limb joint above the knee" + std::string(parts_note(knee)));
            why(left ? ltoes : rtoes, "the chain's end below the ankle");
        }
        auto headish = [&](int i) {
            const auto& b = rc.parts[i].base;
            return rc.parts[i].side == 0 && contains(b, "head") && !contains(b, "top") && !contains(b, "end") &&
                   !contains(b, "nub") && !contains(b, "face");
        };
        int headj = rc.shallowest(headish);
        int neckj = rc.shallowest([&](int i) {
            return rc.parts[i].side == 0 && contains(rc.parts[i].base, "neck") && (headj < 0 || rc.under(headj, i));
        });
        // No neck joint (spine -> head): the neck is the head's base. Taking the joint below
        // the head put the neck on a low spine joint and the chest on the root, and "hand
        // raised" fired with the wrist well below the shoulder.
        if (neckj < 0) neckj = headj;
        int top = -1;
        if (headj >= 0) {
            for (int c : rc.children[headj]) {
                const auto& b = rc.parts[c].base;
                if (rc.is_end(c) || contains(b, "top") || contains(b, "end") || contains(b, "nub")) {
                    top = c;
                    break;
                }
            }
            if (top < 0 && neckj >= 0) {
                // No end site above the head (Second Life Bento): extrapolate one head length.
                top = headj;
                map.headtop_extrapolation = 1.0f;
            }
        }
        // The chest is the spine joint the arms hang from (the clavicles' parent, else the
        // upper arms'); without arms to go by, the joint below the neck.
        int chestj = -1;
        for (Joint arm : {lclavicle, lshoulder}) {
            const int left_arm = map.node[arm], right_arm = map.node[arm == lclavicle ? rclavicle : rshoulder];
            if (chestj < 0 && left_arm >= 0 && right_arm >= 0 && left_arm != right_arm)
                chestj = rc.common_ancestor(left_arm, right_arm);
        }
        // A chest at the neck's very place (a zero-length bone between them) is the joint below.
        if (chestj < 0 || chestj == neckj || (neckj >= 0 && (rc.rest[chestj] - rc.rest[neckj]).norm() < 1e-9))
            chestj = rc.up(neckj);
        // belly: the spine joint halfway between root and chest.
        int bellyj = chestj;
        // The body's root is the joint both legs and the spine hang from (the pelvis), not
        // the file's root when that is a point on the floor above which the hips hang
        // (Unreal's root -> pelvis, many Unity and Blender exports): measured from the floor
        // point, "foot raised" was on in every frame of a walk. The file's root transform
        // still applies above it (forward kinematics runs from the file's root).
        if (map.node[lhip] >= 0 && map.node[rhip] >= 0 && chestj >= 0)
            map.node[root] = rc.common_ancestor(rc.common_ancestor(map.node[lhip], map.node[rhip]), chestj);
        if (chestj >= 0) {
            std::vector<int> spine;
            for (int a = chestj; a >= 0 && a != map.node[root] && rc.under(a, map.node[root]); a = rc.up(a))
                spine.push_back(a);
            if (!spine.empty()) bellyj = spine[spine.size() / 2];
        }
        map.node[head] = headj;
        map.node[headtop] = top;
        map.node[neck] = neckj;
        map.node[chest] = chestj;
        map.node[belly] = bellyj;
        why(head, "named head");
        why(headtop, map.headtop_extrapolation > 0 ? "one neck-to-head length above the head (no end site)"
                                                   : "the end of the chain above the head");
        why(neck, neckj == headj ? "the head's base (the rig has no neck joint)" : "named neck");
        why(chest, "the spine joint the arms hang from");
        why(belly, "the spine joint halfway between the root and the chest");
        if (map.node[root] != 0)
            why(root,
                "the joint both legs and the spine hang from (the file's root, " + sk.nodes[0].name + ", is above it)");
        else
            why(root, "the file's root, which both legs and the spine hang from");
        // A limb must hang from the body, not be the root itself.
        for (Joint j : {lhip, rhip, lshoulder, rshoulder})
            if (map.node[j] == map.node[root]) map.node[j] = -1;
    }
    for (const auto& [joint, node] : sk.assigned) {
        map.node[static_cast<std::size_t>(joint)] = node;
        r.why[static_cast<std::size_t>(joint)] = "your joint map";
        if (joint == headtop) map.headtop_extrapolation = 0;
    }
    std::string missing;
    for (std::size_t j = 0; j < kJointCount; ++j)
        if (map.node[j] < 0) missing += (missing.empty() ? "" : ", ") + std::string(kJointNames[j]);
    if (!missing.empty()) {
        std::string names;
        for (const auto& n : sk.nodes)
            if (!n.end_site) names += (names.empty() ? "" : " ") + n.name;
        fail_in_file(
            path, "cannot map the rig to the standard skeleton: missing " + missing + " (rig joints: " + names + ")");
    }
    return map;
}

}  // namespace kinedex
