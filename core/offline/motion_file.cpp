#include "kinedex/core/offline/motion_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/offline/text.hpp"

namespace kinedex {
namespace fs = std::filesystem;

namespace {
std::string extension_of(const std::string& path) {
    return lower(fs::path(path).extension().string());
}
}  // namespace

bool is_motion_file(const std::string& path) {
    const std::string e = extension_of(path);
    return e == ".bvh" || e == ".amc";
}

Motion MotionLoader::read_file_as_is(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec))
        fail_in_file(path, "is a directory, not a motion file (index and eval take folders)");
    if (!fs::exists(path, ec)) fail_in_file(path, "no such file");
    const std::string e = extension_of(path);
    if (e == ".bvh") return read_bvh(path, options_.run_jobs);
    if (e == ".amc") {
        if (!fs::exists(path)) fail_in_file(path, "no such file");
        if (!options_.asf.empty()) return read_amc(path, skeleton(options_.asf));
        const std::string folder = fs::path(path).parent_path().string();
        auto listed = asfs_.find(folder);
        if (listed == asfs_.end()) listed = asfs_.emplace(folder, asf_files_beside(path)).first;
        return read_amc(path, skeleton(choose_asf_for(path, listed->second)));
    }
    fail_in_file(path, "unknown motion format (expected .bvh or .amc)");
}

Motion MotionLoader::read(const std::string& path) {
    Motion m = read_file_as_is(path);
    if (options_.joint_map) assign_joints(m.skeleton, *options_.joint_map, path);
    return m;
}

const Skeleton& MotionLoader::skeleton(const std::string& asf_path) {
    auto it = skeletons_.find(asf_path);
    if (it == skeletons_.end()) it = skeletons_.emplace(asf_path, read_asf(asf_path)).first;
    return it->second;
}

Motion read_motion(const std::string& path, const LoadOptions& options) {
    return MotionLoader(options).read(path);
}

namespace {
constexpr float kMaxCoordinate = 1e9f;
}  // namespace

void validate_poses(const std::string& path, const Poses& poses, const BodyUnits& u, std::size_t first_frame_line) {
    for (int f = 0; f < poses.frames; ++f) {
        const Vec3* p = poses.frame(f);
        for (std::size_t j = 0; j < kJointCount; ++j)
            // Far past any body (a kilometre in millimetres is 1e6): a value out of range.
            if (!(std::fabs(p[j].x) < kMaxCoordinate && std::fabs(p[j].y) < kMaxCoordinate &&
                  std::fabs(p[j].z) < kMaxCoordinate)) {
                const std::string what = "frame " + std::to_string(f) + ": joint " + std::string(kJointNames[j]) +
                                         " is out of range (values too large or not finite)";
                if (first_frame_line > 0) fail_at_line(path, first_frame_line + static_cast<std::size_t>(f), what);
                fail_in_file(path, what);
            }
    }
    const float sizes[] = {u.humerus_l, u.humerus_r, u.shoulder_width, u.hip_width, u.femur_l, u.femur_r};
    const char* names[] = {"left humerus", "right humerus", "shoulder width", "hip width", "left femur", "right femur"};
    for (int i = 0; i < 6; ++i)
        if (!(sizes[i] > 0) || !std::isfinite(sizes[i]))
            fail_in_file(path, std::string("the rig's ") + names[i] + " has zero length");
}

LoadedMotion MotionLoader::load(const std::string& path) {
    LoadedMotion lm;
    lm.motion = read(path);
    lm.rig = map_rig(lm.motion.skeleton, path);
    lm.poses = compute_poses(lm.motion, lm.rig, options_.up);
    lm.units = rest_body_units(lm.motion.skeleton, lm.rig);
    validate_poses(path, lm.poses, lm.units, lm.motion.first_frame_line);
    return lm;
}

LoadedMotion load_motion(const std::string& path, const LoadOptions& options) {
    return MotionLoader(options).load(path);
}

std::vector<std::string> expand_motion_paths(const std::vector<std::string>& args) {
    std::vector<std::string> out;
    for (const auto& a : args) {
        std::error_code ec;
        if (fs::is_directory(a, ec)) {
            std::vector<std::string> found;
            for (auto it = fs::recursive_directory_iterator(a, ec); it != fs::recursive_directory_iterator();
                 it.increment(ec)) {
                if (ec) break;
                if (it->is_regular_file(ec) && is_motion_file(it->path().string()))
                    found.push_back(it->path().string());
            }
            std::sort(found.begin(), found.end());
            out.insert(out.end(), found.begin(), found.end());
        } else {
            out.push_back(a);
        }
    }
    return out;
}

Clip Clip::at_rate(double fps) const {
    if (!in_seconds) return *this;
    Clip c = *this;
    c.start = static_cast<int>(std::lround(start_s * fps));
    c.end = std::max(c.start + 1, static_cast<int>(std::lround(end_s * fps)));
    return c;
}

Clip parse_clip(const std::string& text) {
    Clip c;
    c.file = text;
    auto at = text.rfind('@');
    if (at == std::string::npos) return c;
    std::string range = text.substr(at + 1);
    auto colon = range.find(':');
    if (colon != std::string::npos && colon > 1 && range[colon - 1] == 's' && range.size() > colon + 2 &&
        range.back() == 's') {
        double s = 0, e = 0;
        if (parse_number(range.substr(0, colon - 1), s) &&
            parse_number(range.substr(colon + 1, range.size() - colon - 2), e)) {
            c.file = text.substr(0, at);
            if (!(s >= 0 && e > s && e < 1e7)) throw InputError(text + ": clip range must satisfy 0 <= START < END");
            c.in_seconds = true;
            c.start_s = s;
            c.end_s = e;
            return c;
        }
    }
    long s = 0, e = 0;
    if (colon == std::string::npos || !parse_int(range.substr(0, colon), s) || !parse_int(range.substr(colon + 1), e))
        return c;  // not a range: the '@' belongs to the file name
    c.file = text.substr(0, at);
    if (s < 0 || e <= s) throw InputError(text + ": clip range must satisfy 0 <= START < END");
    c.start = static_cast<int>(s);
    c.end = static_cast<int>(e);
    return c;
}

}  // namespace kinedex
