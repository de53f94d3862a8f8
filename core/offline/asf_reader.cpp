// ASF: keyword sections (:units, :root, :bonedata, :hierarchy); '#' starts a comment line.
#include <cmath>
#include <functional>
#include <map>
#include <numbers>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/text.hpp"
#include "kinedex/core/runtime/rotation.hpp"

namespace kinedex {
namespace {

struct AsfBone {
    std::string name;
    Eigen::Vector3d direction = Eigen::Vector3d::Zero();
    double length = 0;
    Eigen::Vector3d axis_angles = Eigen::Vector3d::Zero();
    std::string axis_order = "XYZ";
    std::vector<std::string> dofs;
    std::size_t line = 0;
};

struct AsfParser {
    AsfParser(const std::string& p, std::string_view text) : path(p), lines(text) {}
    const std::string& path;
    LineReader lines;
    double length_unit = 1.0;  // ASF `length`: file values are inches times this factor
    bool degrees = true;
    std::vector<std::string> root_order;
    std::string root_axis = "XYZ";
    Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
    Eigen::Vector3d root_orientation = Eigen::Vector3d::Zero();
    std::vector<AsfBone> bones;
    std::map<std::string, std::vector<std::string>> children;
    bool saw_hierarchy = false;

    [[noreturn]] void fail(const std::string& msg) { fail_at_line(path, lines.line_no(), msg); }

    double number(Tokens& t, const char* what) {
        std::string_view tok;
        double v;
        if (!t.next(tok)) fail(std::string("missing ") + what);
        if (!parse_number(tok, v)) fail(std::string("bad number '") + std::string(tok) + "' for " + what);
        return v;
    }
    Eigen::Vector3d vector3(Tokens& t, const char* what) {
        Eigen::Vector3d v;
        for (int i = 0; i < 3; ++i) v[i] = number(t, what);
        return v;
    }

    static std::string_view keyword_of(std::string_view line) {
        Tokens t(line);
        std::string_view k;
        return t.next(k) ? k : std::string_view{};
    }

    // Returns the next non-comment, non-blank line; false at the end.
    bool next(std::string_view& line) {
        while (lines.next(line)) {
            line = trim(line);
            if (line.empty() || line.front() == '#') continue;
            return true;
        }
        return false;
    }

    void parse(std::string_view text);
    void parse_units(std::string_view& line, bool& have_line);
    void parse_root(std::string_view& line, bool& have_line);
    void parse_bonedata(std::string_view& line, bool& have_line);
    void parse_hierarchy();
    Skeleton build();
};

void AsfParser::parse(std::string_view) {
    std::string_view line;
    bool have_line = next(line);
    while (have_line) {
        std::string key = lower(keyword_of(line));
        if (key == ":units")
            parse_units(line, have_line);
        else if (key == ":root")
            parse_root(line, have_line);
        else if (key == ":bonedata")
            parse_bonedata(line, have_line);
        else if (key == ":hierarchy") {
            parse_hierarchy();
            have_line = next(line);
        } else {
            // :version, :name, :documentation and its free text: skip to the next section.
            do {
                have_line = next(line);
            } while (have_line && line.front() != ':');
        }
    }
}

void AsfParser::parse_units(std::string_view& line, bool& have_line) {
    while ((have_line = next(line)) && line.front() != ':') {
        Tokens t(line);
        std::string_view k, v;
        t.next(k);
        std::string key = lower(k);
        if (key == "length")
            length_unit = number(t, "length unit");
        else if (key == "angle") {
            if (!t.next(v)) fail("missing angle unit");
            std::string unit = lower(v);
            if (unit == "deg" || unit == "degrees")
                degrees = true;
            else if (unit == "rad" || unit == "radians")
                degrees = false;
            else
                fail("unknown angle unit '" + std::string(v) + "'");
        }
    }
    if (!(length_unit > 0)) fail("length unit must be positive");
}

void AsfParser::parse_root(std::string_view& line, bool& have_line) {
    while ((have_line = next(line)) && line.front() != ':') {
        Tokens t(line);
        std::string_view k, v;
        t.next(k);
        std::string key = lower(k);
        if (key == "order") {
            while (t.next(v)) root_order.push_back(lower(v));
        } else if (key == "axis") {
            if (!t.next(v)) fail("missing root axis order");
            root_axis = lower(v);
        } else if (key == "position") {
            root_position = vector3(t, "root position");
        } else if (key == "orientation") {
            root_orientation = vector3(t, "root orientation");
        }
    }
}

void AsfParser::parse_bonedata(std::string_view& line, bool& have_line) {
    have_line = next(line);
    while (have_line && line.front() != ':') {
        if (lower(keyword_of(line)) != "begin") fail("expected 'begin' of a bone");
        AsfBone bone;
        bone.line = lines.line_no();
        bool ended = false;
        while (next(line)) {
            if (line.front() == ':') fail("bone '" + bone.name + "' has no 'end'");
            Tokens t(line);
            std::string_view k, v;
            t.next(k);
            std::string key = lower(k);
            if (key == "end") {
                ended = true;
                break;
            }
            if (key == "name") {
                if (!t.next(v)) fail("missing bone name");
                bone.name = std::string(v);
            } else if (key == "direction") {
                bone.direction = vector3(t, "bone direction");
            } else if (key == "length") {
                bone.length = number(t, "bone length");
            } else if (key == "axis") {
                bone.axis_angles = vector3(t, "bone axis");
                if (t.next(v)) bone.axis_order = lower(v);
            } else if (key == "dof") {
                while (t.next(v)) bone.dofs.push_back(lower(v));
            }
            // id, bodymass, cofmass and limits (with their continuation lines) are not needed.
        }
        if (!ended) fail("file ends inside bone '" + bone.name + "'");
        if (bone.name.empty()) fail_at_line(path, bone.line, "bone without a name");
        bones.push_back(std::move(bone));
        have_line = next(line);
    }
}

void AsfParser::parse_hierarchy() {
    std::string_view line;
    if (!next(line) || lower(keyword_of(line)) != "begin") fail("expected 'begin' of :hierarchy");
    while (true) {
        if (!next(line)) fail("file ends inside :hierarchy");
        Tokens t(line);
        std::string_view parent, child;
        t.next(parent);
        if (lower(parent) == "end") break;
        auto& list = children[std::string(parent)];
        while (t.next(child)) list.emplace_back(child);
    }
    saw_hierarchy = true;
}

// Composition of rotations about fixed axes in the order the string names them:
// "XYZ" applies X first, so C = Rz * Ry * Rx.
Eigen::Matrix3d fixed_axis_rotation(const std::string& order, const Eigen::Vector3d& angles,
                                    const std::function<void(const std::string&)>& fail) {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (char c : order) {
        if (c < 'x' || c > 'z') fail("bad axis order '" + order + "'");
        int i = c - 'x';
        r = axis_rotation(static_cast<Axis>(i), angles[i]) * r;
    }
    return r;
}

Skeleton AsfParser::build() {
    if (!saw_hierarchy) fail_in_file(path, "no :hierarchy section");
    const double to_radians = degrees ? std::numbers::pi / 180.0 : 1.0;
    // The reference measures in inches: metres = value / unit * 2.54 / 100.
    const double to_metres = 0.0254 / length_unit;
    auto failer = [&](const std::string& m) { fail_in_file(path, m); };

    Skeleton sk;
    std::map<std::string, int> bone_index;
    for (std::size_t i = 0; i < bones.size(); ++i) {
        if (!bone_index.emplace(bones[i].name, static_cast<int>(i)).second)
            fail_at_line(path, bones[i].line, "bone '" + bones[i].name + "' defined twice");
    }

    SkeletonNode rootn;
    rootn.name = "root";
    rootn.bone_end = true;
    rootn.axis = fixed_axis_rotation(root_axis, root_orientation * to_radians, failer);
    rootn.offset = root_position * to_metres;
    int channel = 0;
    rootn.first_channel = 0;
    std::vector<RotationChannel> rots;
    for (const auto& d : root_order) {
        if (d == "tx" || d == "ty" || d == "tz")
            rootn.translation[d[1] - 'x'] = channel;
        else if (d == "rx" || d == "ry" || d == "rz")
            rots.push_back({static_cast<Axis>(d[1] - 'x'), channel});
        else
            fail_in_file(path, "unknown root channel '" + d + "'");
        ++channel;
    }
    // Root rotation channels compose in the root's axis order (fixed axes).
    for (auto it = root_axis.rbegin(); it != root_axis.rend(); ++it)
        for (const auto& r : rots)
            if (static_cast<int>(r.axis) == *it - 'x') rootn.rotation.push_back(r);
    rootn.channel_count = channel;
    sk.nodes.push_back(rootn);

    // Depth-first from the root, so that parents precede children.
    std::vector<std::pair<std::string, int>> stack{{"root", 0}};
    std::vector<bool> placed(bones.size(), false);
    while (!stack.empty()) {
        auto [pname, pindex] = stack.back();
        stack.pop_back();
        auto it = children.find(pname);
        if (it == children.end()) continue;
        for (auto c = it->second.rbegin(); c != it->second.rend(); ++c) {
            auto b = bone_index.find(*c);
            if (b == bone_index.end()) fail_in_file(path, ":hierarchy names unknown bone '" + *c + "'");
            if (placed[b->second]) fail_in_file(path, ":hierarchy places bone '" + *c + "' twice");
            placed[b->second] = true;
            const AsfBone& bone = bones[b->second];
            SkeletonNode n;
            n.name = bone.name;
            n.parent = pindex;
            n.bone_end = true;
            n.offset = bone.direction.normalized() * bone.length * to_metres;
            if (bone.direction.norm() == 0) n.offset.setZero();
            n.axis = fixed_axis_rotation(bone.axis_order, bone.axis_angles * to_radians, failer);
            n.first_channel = channel;
            std::vector<RotationChannel> brots;
            for (const auto& d : bone.dofs) {
                if (d == "tx" || d == "ty" || d == "tz")
                    n.translation[d[1] - 'x'] = channel;
                else if (d == "rx" || d == "ry" || d == "rz")
                    brots.push_back({static_cast<Axis>(d[1] - 'x'), channel});
                else if (d != "l")
                    fail_at_line(path, bone.line, "unknown dof '" + d + "' of bone '" + bone.name + "'");
                ++channel;
            }
            // AMC dofs rotate about fixed axes in listed order: intrinsic order is reversed.
            n.rotation.assign(brots.rbegin(), brots.rend());
            n.channel_count = channel - n.first_channel;
            sk.nodes.push_back(std::move(n));
            stack.emplace_back(bone.name, static_cast<int>(sk.nodes.size()) - 1);
        }
    }
    sk.channel_count = channel;
    sk.length_scale = to_metres;
    return sk;
}

}  // namespace

Skeleton parse_asf(const std::string& path, std::string_view text_with_bom) {
    const std::string_view text = without_bom(text_with_bom);
    AsfParser p(path, text);
    p.parse(text);
    return p.build();
}

Skeleton read_asf(const std::string& path) {
    return parse_asf(path, read_file(path));
}

}  // namespace kinedex
