#include <fmt/format.h>

#include <numbers>

#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"

namespace kinedex {
namespace {

const char* channel_name(bool rotation, Axis a) {
    static const char* names[2][3] = {{"Xposition", "Yposition", "Zposition"}, {"Xrotation", "Yrotation", "Zrotation"}};
    return names[rotation ? 1 : 0][static_cast<int>(a)];
}

// Writes node i and its children depth first, and appends the channels in the order the
// file lists them (a reader numbers channels in that order, whatever the node order).
void write_node(const Skeleton& sk, const std::vector<std::vector<int>>& children, int i, int depth, std::string& out,
                std::vector<int>& file_order) {
    const SkeletonNode& n = sk.nodes[i];
    const std::string pad(depth, '\t');
    if (n.end_site)
        out += pad + "End Site\n";
    else
        out += pad + (n.parent < 0 ? "ROOT " : "JOINT ") + n.name + "\n";
    out += pad + "{\n";
    out += fmt::format("{}\tOFFSET {:.6f} {:.6f} {:.6f}\n", pad, n.offset.x(), n.offset.y(), n.offset.z());
    if (!n.end_site) {
        // Channels in index order; the writer keeps each node's channels contiguous.
        std::vector<std::pair<int, std::string>> ch;
        for (int a = 0; a < 3; ++a)
            if (n.translation[a] >= 0) ch.emplace_back(n.translation[a], channel_name(false, static_cast<Axis>(a)));
        for (const auto& r : n.rotation) ch.emplace_back(r.channel, channel_name(true, r.axis));
        std::sort(ch.begin(), ch.end());
        out += fmt::format("{}\tCHANNELS {}", pad, ch.size());
        for (const auto& c : ch) {
            out += " " + c.second;
            file_order.push_back(c.first);
        }
        out += "\n";
    }
    for (int c : children[i]) write_node(sk, children, c, depth + 1, out, file_order);
    out += pad + "}\n";
}

}  // namespace

std::string format_bvh(const Motion& m) {
    const Skeleton& sk = m.skeleton;
    if (sk.nodes.empty() || sk.nodes[0].bone_end)
        fail_in_file(m.path, "only BVH-style skeletons can be written as BVH");
    std::vector<std::vector<int>> children(sk.nodes.size());
    for (std::size_t i = 1; i < sk.nodes.size(); ++i) children[sk.nodes[i].parent].push_back(static_cast<int>(i));
    std::string out = "HIERARCHY\n";
    std::vector<int> file_order;
    write_node(sk, children, 0, 0, out, file_order);
    std::vector<char> is_rotation(sk.channel_count, 0);
    for (const auto& n : sk.nodes)
        for (const auto& r : n.rotation) is_rotation[r.channel] = 1;
    out += fmt::format("MOTION\nFrames: {}\nFrame Time: {:.8f}\n", m.frames, 1.0 / m.fps);
    const double to_deg = 180.0 / std::numbers::pi;
    for (int f = 0; f < m.frames; ++f) {
        const float* row = m.frame(f);
        for (std::size_t k = 0; k < file_order.size(); ++k) {
            const int c = file_order[k];
            if (k) out += ' ';
            out += fmt::format("{:.6f}", is_rotation[c] ? row[c] * to_deg : row[c]);
        }
        out += '\n';
    }
    return out;
}

}  // namespace kinedex
