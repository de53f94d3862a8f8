#include <fmt/format.h>

#include <numbers>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/error.hpp"

namespace kinedex {
namespace {

const char* axis_name(Axis a) {
    return a == Axis::x ? "x" : a == Axis::y ? "y" : "z";
}

// The rotation that moves node i's bone: its parent's, or none under the root.
const SkeletonNode* moving_node(const Skeleton& sk, std::size_t i) {
    const int p = sk.nodes[i].parent;
    return p <= 0 ? nullptr : &sk.nodes[p];
}

// ASF dofs rotate about fixed axes in listed order, the reverse of the intrinsic order.
std::vector<RotationChannel> dof_order(const SkeletonNode* n) {
    if (!n) return {};
    return {n->rotation.rbegin(), n->rotation.rend()};
}

void check_writable(const Motion& m, const std::vector<std::string>& names) {
    if (m.skeleton.nodes.empty() || m.skeleton.nodes[0].bone_end || names.size() != m.skeleton.nodes.size())
        fail_in_file(m.path, "only BVH-style skeletons with a bone name per node can be written as ASF/AMC");
}

constexpr double kInch = 0.0254;

}  // namespace

std::string format_asf(const Motion& m, const std::vector<std::string>& names) {
    check_writable(m, names);
    const Skeleton& sk = m.skeleton;
    std::string out = ":version 1.10\n:name kinedex\n:units\n  mass 1.0\n  length 1.0\n  angle deg\n";
    out += ":documentation\n  written by kinedex; lengths in inches\n";
    // Root: BVH intrinsic order z, x, y is fixed-axis order y, x, z.
    std::string axis;
    for (auto it = sk.nodes[0].rotation.rbegin(); it != sk.nodes[0].rotation.rend(); ++it) axis += axis_name(it->axis);
    for (char& c : axis) c = static_cast<char>(c - 'a' + 'A');
    out += ":root\n  order TX TY TZ";
    for (const auto& r : sk.nodes[0].rotation)
        out += fmt::format(" R{}", static_cast<char>(axis_name(r.axis)[0] - 'a' + 'A'));
    out += fmt::format("\n  axis {}\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n", axis.empty() ? "XYZ" : axis);
    for (std::size_t i = 1; i < sk.nodes.size(); ++i) {
        const SkeletonNode& n = sk.nodes[i];
        const double len = n.offset.norm();
        const Eigen::Vector3d dir = len > 0 ? Eigen::Vector3d(n.offset / len) : Eigen::Vector3d(0, 1, 0);
        out += fmt::format(
            "  begin\n    id {}\n    name {}\n    direction {:.9f} {:.9f} {:.9f}\n    length {:.9f}\n"
            "    axis 0 0 0 XYZ\n",
            i, names[i], dir.x(), dir.y(), dir.z(), len / kInch);
        auto dofs = dof_order(moving_node(sk, i));
        if (!dofs.empty()) {
            out += "    dof";
            for (const auto& r : dofs) out += fmt::format(" r{}", axis_name(r.axis));
            out += "\n";
        }
        out += "  end\n";
    }
    out += ":hierarchy\n  begin\n";
    for (std::size_t p = 0; p < sk.nodes.size(); ++p) {
        std::string line;
        for (std::size_t c = 1; c < sk.nodes.size(); ++c)
            if (sk.nodes[c].parent == static_cast<int>(p)) line += " " + names[c];
        if (!line.empty()) out += "    " + (p == 0 ? std::string("root") : names[p]) + line + "\n";
    }
    return out + "  end\n";
}

std::string format_amc(const Motion& m, const std::vector<std::string>& names) {
    check_writable(m, names);
    const Skeleton& sk = m.skeleton;
    const double deg = 180.0 / std::numbers::pi;
    std::string out = ":FULLY-SPECIFIED\n:DEGREES\n";
    for (int f = 0; f < m.frames; ++f) {
        const float* ch = m.frame(f);
        out += fmt::format("{}\nroot", f + 1);
        const SkeletonNode& r = sk.nodes[0];
        for (int a = 0; a < 3; ++a)
            out += fmt::format(" {:.6f}", (r.translation[a] >= 0 ? ch[r.translation[a]] : 0.0) / kInch);
        for (const auto& rc : r.rotation) out += fmt::format(" {:.6f}", ch[rc.channel] * deg);
        out += "\n";
        for (std::size_t i = 1; i < sk.nodes.size(); ++i) {
            auto dofs = dof_order(moving_node(sk, i));
            if (dofs.empty()) continue;
            out += names[i];
            for (const auto& rc : dofs) out += fmt::format(" {:.6f}", ch[rc.channel] * deg);
            out += "\n";
        }
    }
    return out;
}

}  // namespace kinedex
