#include "kinedex/core/runtime/humanoid_rig.hpp"

#include "kinedex/core/runtime/error.hpp"

namespace kinedex {

using B = HumanoidBone;
namespace {
constexpr int id(B b) {
    return static_cast<int>(b);
}
}  // namespace

const std::array<HumanoidBoneInfo, kHumanoidBoneCount> kHumanoidBones = {{
    {"Hips", -1, true},
    {"Spine", id(B::hips), true},
    {"Chest", id(B::spine), false},
    {"UpperChest", id(B::chest), false},
    {"Neck", id(B::upper_chest), false},
    {"Head", id(B::neck), true},
    {"LeftUpperLeg", id(B::hips), true},
    {"LeftLowerLeg", id(B::left_upper_leg), true},
    {"LeftFoot", id(B::left_lower_leg), true},
    {"LeftToes", id(B::left_foot), false},
    {"RightUpperLeg", id(B::hips), true},
    {"RightLowerLeg", id(B::right_upper_leg), true},
    {"RightFoot", id(B::right_lower_leg), true},
    {"RightToes", id(B::right_foot), false},
    {"LeftShoulder", id(B::upper_chest), false},
    {"LeftUpperArm", id(B::left_shoulder), true},
    {"LeftLowerArm", id(B::left_upper_arm), true},
    {"LeftHand", id(B::left_lower_arm), true},
    {"LeftMiddleProximal", id(B::left_hand), false},
    {"RightShoulder", id(B::upper_chest), false},
    {"RightUpperArm", id(B::right_shoulder), true},
    {"RightLowerArm", id(B::right_upper_arm), true},
    {"RightHand", id(B::right_lower_arm), true},
    {"RightMiddleProximal", id(B::right_hand), false},
}};

namespace {

// Every HumanBodyBones name: the bones above, then the others (-1).
std::vector<std::pair<std::string, int>> all_humanoid_names() {
    std::vector<std::pair<std::string, int>> out;
    for (int b = 0; b < kHumanoidBoneCount; ++b) out.emplace_back(std::string(kHumanoidBones[b].name), b);
    for (const char* other : {"Jaw", "LeftEye", "RightEye", "LastBone"}) out.emplace_back(other, -1);
    for (const char* side : {"Left", "Right"})
        for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Little"})
            for (const char* part : {"Proximal", "Intermediate", "Distal"}) {
                std::string name = std::string(side) + finger + part;
                if (!(name == "LeftMiddleProximal" || name == "RightMiddleProximal")) out.emplace_back(name, -1);
            }
    return out;
}

std::uint32_t name_hash(std::string_view s) {
    std::uint32_t h = 2166136261u;  // FNV-1a
    for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 16777619u;
    return h;
}

// An open-addressing table of the names, built once: a lookup per message of a frame's
// fifty is a hash and (almost always) one comparison.
struct NameTable {
    static constexpr std::uint32_t kSlots = 256;
    std::vector<std::pair<std::string, int>> names = all_humanoid_names();
    std::array<int, kSlots> slot{};  // index into names + 1; 0: empty
    NameTable() {
        for (std::size_t i = 0; i < names.size(); ++i) {
            std::uint32_t h = name_hash(names[i].first) % kSlots;
            while (slot[h] != 0) h = (h + 1) % kSlots;
            slot[h] = static_cast<int>(i) + 1;
        }
    }
};

}  // namespace

std::optional<int> humanoid_bone_of(std::string_view name) {
    static const NameTable table;
    for (std::uint32_t h = name_hash(name) % NameTable::kSlots; table.slot[h] != 0; h = (h + 1) % NameTable::kSlots) {
        const auto& [known, bone] = table.names[static_cast<std::size_t>(table.slot[h] - 1)];
        if (known == name) return bone;
    }
    return std::nullopt;
}

HumanoidSkeleton humanoid_skeleton(const std::array<bool, kHumanoidBoneCount>& present,
                                   const std::array<Eigen::Vector3d, kHumanoidBoneCount>& local_position) {
    std::string missing;
    for (int b = 0; b < kHumanoidBoneCount; ++b)
        if (kHumanoidBones[b].required && !present[b])
            missing += std::string(missing.empty() ? "" : ", ") + std::string(kHumanoidBones[b].name);
    if (!missing.empty()) throw Error("the stream lacks bones the 24 standard joints need: " + missing);

    HumanoidSkeleton out;
    out.node.fill(-1);
    Skeleton& sk = out.skeleton;
    auto add_node = [&sk](std::string name, int parent, const Eigen::Vector3d& offset, bool end_site) {
        SkeletonNode n;
        n.name = std::move(name);
        n.parent = parent;
        n.offset = offset;
        n.end_site = end_site;
        n.first_channel = sk.channel_count;
        if (!end_site) {
            if (parent < 0) n.translation = {sk.channel_count, sk.channel_count + 1, sk.channel_count + 2};
            const int first_rotation = sk.channel_count + (parent < 0 ? 3 : 0);
            int c = first_rotation;
            for (Axis a : {Axis::z, Axis::x, Axis::y}) n.rotation.push_back({a, c++});
            n.channel_count = c - sk.channel_count;
            sk.channel_count = c;
        }
        sk.nodes.push_back(std::move(n));
        return static_cast<int>(sk.nodes.size()) - 1;
    };
    // A bone hangs from its nearest ancestor that was sent (Chest, UpperChest, Neck and the
    // shoulders are optional in Unity's avatar).
    for (int b = 0; b < kHumanoidBoneCount; ++b) {
        if (!present[b]) continue;
        int parent = kHumanoidBones[b].parent;
        while (parent >= 0 && !present[parent]) parent = kHumanoidBones[parent].parent;
        // The hips' position comes with every frame (the stream's root position).
        out.node[b] = add_node(std::string(kHumanoidBones[b].name), parent < 0 ? -1 : out.node[parent],
                               parent < 0 ? Eigen::Vector3d::Zero() : local_position[b], false);
    }
    auto node = [&out](B b) { return out.node[id(b)]; };
    auto offset = [&sk, &node](B b) { return sk.nodes[node(b)].offset; };

    RigMap& rig = out.rig;
    rig.node[root] = node(B::hips);
    // The chest is the spine bone the arms hang from; the belly the spine bone below it.
    const int arm_parent = sk.nodes[node(B::left_upper_arm)].parent;
    const int chest_node = present[id(B::left_shoulder)] ? sk.nodes[node(B::left_shoulder)].parent : arm_parent;
    rig.node[chest] = chest_node;
    const int below_chest = sk.nodes[chest_node].parent;
    rig.node[belly] = below_chest >= 0 && below_chest != node(B::hips) ? below_chest : chest_node;
    // Without a neck bone the neck is the head's base.
    rig.node[neck] = present[id(B::neck)] ? node(B::neck) : node(B::head);
    rig.node[head] = node(B::head);
    // The head top continues the neck-to-head line (with no neck, half the chest-to-head one).
    rig.node[headtop] = add_node("HeadTop", node(B::head), offset(B::head) * (present[id(B::neck)] ? 1.0 : 0.5), true);
    struct Side {
        B upper_leg, lower_leg, foot, toes, shoulder, upper_arm, lower_arm, hand, fingers;
        Joint hip, knee, ankle, toe, clavicle, shoulder_joint, elbow, wrist, finger;
        const char* prefix;
    };
    const Side sides[2] = {{B::left_upper_leg, B::left_lower_leg, B::left_foot, B::left_toes, B::left_shoulder,
                            B::left_upper_arm, B::left_lower_arm, B::left_hand, B::left_middle_proximal, lhip, lknee,
                            lankle, ltoes, lclavicle, lshoulder, lelbow, lwrist, lfingers, "Left"},
                           {B::right_upper_leg, B::right_lower_leg, B::right_foot, B::right_toes, B::right_shoulder,
                            B::right_upper_arm, B::right_lower_arm, B::right_hand, B::right_middle_proximal, rhip,
                            rknee, rankle, rtoes, rclavicle, rshoulder, relbow, rwrist, rfingers, "Right"}};
    for (const Side& s : sides) {
        rig.node[s.hip] = node(s.upper_leg);
        rig.node[s.knee] = node(s.lower_leg);
        rig.node[s.ankle] = node(s.foot);
        // A rig without toes: a point ahead of the ankle (Unity's avatars face +Z), a third
        // of the shin's length.
        rig.node[s.toe] = present[id(s.toes)] ? node(s.toes)
                                              : add_node(std::string(s.prefix) + "ToesEnd", node(s.foot),
                                                         Eigen::Vector3d(0, 0, offset(s.foot).norm() / 3), true);
        rig.node[s.clavicle] = present[id(s.shoulder)] ? node(s.shoulder) : chest_node;
        rig.node[s.shoulder_joint] = node(s.upper_arm);
        rig.node[s.elbow] = node(s.lower_arm);
        rig.node[s.wrist] = node(s.hand);
        // Without finger bones: the forearm's line continued by 0.4 of its length.
        rig.node[s.finger] = present[id(s.fingers)] ? node(s.fingers)
                                                    : add_node(std::string(s.prefix) + "HandEnd", node(s.hand),
                                                               offset(s.hand) * 0.4, true);
    }
    return out;
}

}  // namespace kinedex
