#include "core/offline/rig_map.hpp"

#include <functional>

#include "core/offline/error.hpp"
#include "core/offline/text.hpp"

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

const char* kAsfBones[kJointCount] = {"root",      "lhipjoint", "lfemur",    "ltibia",    "ltoes",     "rhipjoint",
                                      "rfemur",    "rtibia",    "rtoes",     "lowerback", "upperback", "thorax",
                                      "upperneck", "head",      "thorax",    "lclavicle", "lhumerus",  "lwrist",
                                      "lfingers",  "thorax",    "rclavicle", "rhumerus",  "rwrist",    "rfingers"};

struct RigContext {
    const Skeleton& sk;
    std::vector<NameParts> parts;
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
    // The next ancestor that is a real joint at a different place (skips twist/roll helpers
    // and zero-length bones, which several exporters insert).
    int up(int j) const {
        if (j < 0) return -1;
        for (int a = sk.nodes[j].parent; a >= 0; a = sk.nodes[a].parent) {
            const auto& b = parts[a].base;
            if (contains(b, "twist") || contains(b, "roll")) continue;
            if ((rest[a] - rest[j]).norm() < 1e-9) continue;
            return a;
        }
        return -1;
    }
    // Follows first children down to a leaf (an end site where the chain has one).
    int leaf(int j) const {
        while (!children[j].empty()) j = children[j].front();
        return j;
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

RigMap map_rig(const Skeleton& sk, const std::string& path) {
    RigMap map;
    map.node.fill(-1);
    const bool asf = !sk.nodes.empty() && sk.nodes[0].bone_end;
    if (asf) {
        for (std::size_t j = 0; j < kJointCount; ++j) map.node[j] = sk.find(kAsfBones[j]);
    } else if (!sk.nodes.empty()) {
        RigContext rc(sk);
        map.node[root] = 0;
        for (char side : {'L', 'R'}) {
            const bool left = side == 'L';
            auto sided = [&](int i) { return rc.parts[i].side == side; };
            int wrist = rc.shallowest([&](int i) { return sided(i) && contains(rc.parts[i].base, "wrist"); });
            if (wrist < 0)
                wrist = rc.shallowest([&](int i) {
                    const auto& b = rc.parts[i].base;
                    return sided(i) && contains(b, "hand") && !is_finger_word(b);
                });
            int elbow = rc.up(wrist), shoulder = rc.up(elbow);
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
            int knee = rc.up(ankle), hip = rc.up(knee);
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
        if (neckj < 0) neckj = rc.up(headj);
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
        int chestj = rc.up(neckj);
        // belly: the spine joint halfway between root and chest.
        int bellyj = chestj;
        if (chestj >= 0) {
            std::vector<int> spine;
            for (int a = chestj; a > 0; a = rc.up(a)) spine.push_back(a);
            if (!spine.empty()) bellyj = spine[spine.size() / 2];
        }
        map.node[head] = headj;
        map.node[headtop] = top;
        map.node[neck] = neckj;
        map.node[chest] = chestj;
        map.node[belly] = bellyj;
        // A limb must hang from the body, not be the root itself.
        for (Joint j : {lhip, rhip, lshoulder, rshoulder})
            if (map.node[j] == 0) map.node[j] = -1;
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
