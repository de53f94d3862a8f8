// kinedex rig FILE [--json] [--asf FILE] [--up y|z|auto] [--map MAP.json]
// Which rig joint became each of the 24 standard joints and why, the body sizes and the up
// axis: the first thing to run when a feature looks wrong.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "kinedex/core/offline/motion_file.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"

namespace kinedex::cli {
namespace {

struct RigArgs {
    std::string file;
    bool json = false;
    MotionOptions motion;
};

int run_rig(const RigArgs& a) {
    const LoadOptions lo = a.motion.load();
    const Motion m = read_motion(a.file, lo);
    RigReport report;
    const RigMap rig = map_rig(m.skeleton, m.path, &report);
    const bool z_up = is_z_up(m, rig, lo.up);
    const BodyUnits u = rest_body_units(m.skeleton, rig);
    // The rest pose's own shoulder width, to say when the bones' was taken instead.
    const FkPlan plan(m.skeleton, rig, false);
    FkPlan::Context context(plan);
    std::array<Vec3, kJointCount> rest;
    plan.run({}, rest, context);
    const bool folded = u.shoulder_width != body_units(rest.data()).shoulder_width;
    nlohmann::json j;
    j["file"] = m.path;
    j["up"] = z_up ? "z" : "y";
    j["up_detected"] = lo.up == UpAxis::automatic;
    j["joints"] = nlohmann::json::array();
    std::string text = fmt::format("{}: {} joints, up axis {} ({})\n", m.path, m.skeleton.nodes.size(),
                                   z_up ? "Z" : "Y", lo.up == UpAxis::automatic ? "detected" : "as given");
    for (std::size_t k = 0; k < kJointCount; ++k) {
        const std::string node = m.skeleton.nodes[static_cast<std::size_t>(rig.node[k])].name;
        j["joints"].push_back({{"joint", kJointNames[k]}, {"rig_joint", node}, {"why", report.why[k]}});
        text += fmt::format("  {:<10} {:<24} {}\n", kJointNames[k], node, report.why[k]);
    }
    j["body"] = {{"humerus_l", u.humerus_l},      {"humerus_r", u.humerus_r}, {"shoulder_width", u.shoulder_width},
                 {"hip_width", u.hip_width},      {"femur_l", u.femur_l},     {"femur_r", u.femur_r},
                 {"chest_length", u.chest_length}};
    j["shoulder_width_from"] = folded ? "bones (the rest pose folds the clavicles)" : "rest pose";
    text += fmt::format(
        "  body sizes (rest pose, file units): humerus {:.4g} / {:.4g}, shoulder width {:.4g}{}, hip width {:.4g}, "
        "femur {:.4g} / {:.4g}, chest {:.4g}\n",
        u.humerus_l, u.humerus_r, u.shoulder_width,
        folded ? " (from the bones: the rest pose folds the clavicles)" : "", u.hip_width, u.femur_l, u.femur_r,
        u.chest_length);
    print_all(a.json ? j.dump() + "\n" : text);
    return 0;
}

}  // namespace

Command add_rig_command(CLI::App& app) {
    auto a = std::make_shared<RigArgs>();
    CLI::App* cmd = app.add_subcommand("rig", "Show how a rig maps to the 24 standard joints, and why");
    cmd->add_option("FILE", a->file, "Motion file (BVH, or AMC with its ASF)")->required();
    cmd->add_flag("--json", a->json, "Print one JSON object (file, up, joints: [{joint, rig_joint, why}], body)");
    add_motion_options(*cmd, a->motion);
    return {cmd, [a] { return run_rig(*a); }};
}

}  // namespace kinedex::cli
