// Opening a motion file of any supported format, and the clip syntax FILE@START:END.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "kinedex/core/offline/jobs.hpp"
#include "kinedex/core/offline/joint_map.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/features.hpp"
#include "kinedex/core/runtime/kinematics.hpp"
#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

struct LoadOptions {
    std::string asf;  // skeleton for AMC files; empty: the contract's finding rule
    UpAxis up = UpAxis::automatic;
    std::optional<JointMap> joint_map;  // the user's joints (--map), applied to every motion read
    RunJobs run_jobs;                   // for reading a large file on several cores (core has no threads)
};

// A motion with everything the features need.
struct LoadedMotion {
    Motion motion;
    RigMap rig;
    Poses poses;
    BodyUnits units;
};

// Loads motion after motion, reading each folder's list of .asf files and each ASF
// skeleton once: a library of clips shares a few skeletons. One loader per thread (it is
// not shared).
class MotionLoader {
public:
    explicit MotionLoader(LoadOptions options = {}) : options_(std::move(options)) {}
    LoadedMotion load(const std::string& path);
    Motion read(const std::string& path);

private:
    Motion read_file_as_is(const std::string& path);
    const Skeleton& skeleton(const std::string& asf_path);
    LoadOptions options_;
    std::map<std::string, std::vector<std::string>> asfs_;  // folder -> its .asf files
    std::map<std::string, Skeleton> skeletons_;             // .asf path -> skeleton
};

bool is_motion_file(const std::string& path);  // .bvh or .amc, any case
Motion read_motion(const std::string& path, const LoadOptions& options = {});
LoadedMotion load_motion(const std::string& path, const LoadOptions& options = {});
// Checks poses for NaN/infinite values and degenerate body sizes; throws naming the file
// (and the frame's line, given the line of frame 0).
void validate_poses(const std::string& path, const Poses& poses, const BodyUnits& units,
                    std::size_t first_frame_line = 0);

// Every motion file below the arguments: files as given, directories recursively, sorted.
std::vector<std::string> expand_motion_paths(const std::vector<std::string>& args);

// FILE, FILE@START:END (frames) or FILE@1.5s:3.2s (seconds, at the file's own rate).
struct Clip {
    std::string file;
    int start = 0;
    std::optional<int> end;  // exclusive; none: to the end
    bool in_seconds = false;
    double start_s = 0, end_s = 0;
    // The range in frames of a motion at fps (a seconds range rounded to frames).
    Clip at_rate(double fps) const;
};
Clip parse_clip(const std::string& text);  // throws InputError on a bad range

}  // namespace kinedex
