#include "tests/test_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>

#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/runtime/feature_names.hpp"

namespace kinedex::test {

std::string data_dir() {
    if (const char* env = std::getenv("KINEDEX_DATA")) return std::filesystem::is_directory(env) ? env : "";
    std::filesystem::path p = std::filesystem::path(KINEDEX_SOURCE_DIR) / ".." / "shared" / "data";
    return std::filesystem::is_directory(p) ? p.lexically_normal().string() : "";
}

Pose t_pose() {
    Pose p;
    p[root] = {0, 1.0f, 0};
    p[lhip] = {0.1f, 0.95f, 0};
    p[rhip] = {-0.1f, 0.95f, 0};
    p[lknee] = {0.1f, 0.52f, 0};
    p[rknee] = {-0.1f, 0.52f, 0};
    p[lankle] = {0.1f, 0.1f, 0};
    p[rankle] = {-0.1f, 0.1f, 0};
    p[ltoes] = {0.1f, 0.02f, 0.08f};
    p[rtoes] = {-0.1f, 0.02f, 0.08f};
    p[belly] = {0, 1.12f, 0};
    p[chest] = {0, 1.3f, 0};
    p[neck] = {0, 1.5f, 0};
    p[head] = {0, 1.6f, 0};
    p[headtop] = {0, 1.78f, 0};
    p[lclavicle] = p[rclavicle] = p[neck];
    p[lshoulder] = {0.2f, 1.5f, 0};
    p[rshoulder] = {-0.2f, 1.5f, 0};
    p[lelbow] = {0.48f, 1.5f, 0};
    p[relbow] = {-0.48f, 1.5f, 0};
    p[lwrist] = {0.74f, 1.5f, 0};
    p[rwrist] = {-0.74f, 1.5f, 0};
    p[lfingers] = {0.92f, 1.5f, 0};
    p[rfingers] = {-0.92f, 1.5f, 0};
    return p;
}

Vec3 Placement::operator()(Vec3 p) const {
    const float c = std::cos(yaw), s = std::sin(yaw);
    const Vec3 r{c * p.x + s * p.z, p.y, -s * p.x + c * p.z};
    return r * scale + offset;
}

Pose Placement::operator()(const Pose& p) const {
    Pose out;
    for (std::size_t j = 0; j < kJointCount; ++j) out[j] = (*this)(p[j]);
    return out;
}

const Placement kPlacements[4] = {
    {0, 1, {}}, {2.1f, 1, {3, 0, -4}}, {-0.7f, 1.6f, {-1, 0.2f, 2}}, {std::numbers::pi_v<float>, 0.7f, {}}};

FrameCodes features_of(const Pose& p) {
    FeatureTracker tracker(body_units(t_pose().data()), 120.0);
    return tracker.step(p.data());
}

bool bit(const FrameCodes& c, const char* feature) {
    auto f = find_feature(feature);
    EXPECT_TRUE(f.has_value()) << feature;
    return f && ((c[static_cast<int>(f->set)] >> f->bit) & 1);
}

std::vector<MotionFeatures> random_motions(std::mt19937& rng, int count) {
    std::vector<MotionFeatures> out;
    for (int m = 0; m < count; ++m) {
        MotionFeatures mf;
        mf.motion.path = std::to_string(m);  // ("m" + ...: a GCC 12 -Wrestrict false positive)
        const int frames = 50 + static_cast<int>(rng() % 400);
        FrameCodes c{};
        TemplateCode t = 0;
        for (int f = 0; f < frames; ++f) {
            if (rng() % 5 == 0)
                for (int s = 0; s < kSetCount; ++s) c[s] = static_cast<FeatureCode>(c[s] ^ (1u << (rng() % 3)));
            for (int flips = static_cast<int>(rng() % 8); flips < 3; ++flips)  // runs of mostly one change
                t ^= TemplateCode{1} << (rng() % kTemplateFeatureCount);
            mf.codes.push_back(c);
            mf.templates.push_back(t);
        }
        mf.motion.frames = frames;
        out.push_back(std::move(mf));
    }
    return out;
}

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

std::filesystem::path scratch_dir(const std::string& name) {
    struct Scratch {
        std::filesystem::path dir;
        explicit Scratch(std::filesystem::path d) : dir(std::move(d)) { std::filesystem::create_directories(dir); }
        ~Scratch() { std::filesystem::remove_all(dir); }
    };
    static std::map<std::string, std::unique_ptr<Scratch>> made;
    auto& s = made[name];
    if (!s)
        s = std::make_unique<Scratch>(std::filesystem::temp_directory_path() /
                                      (name + "_" + std::to_string(::getpid())));
    return s->dir;
}

CliRun run_kinedex(const std::string& args) {
    namespace fs = std::filesystem;
    const fs::path err = fs::temp_directory_path() / ("kinedex_cli_err_" + std::to_string(::getpid()));
    const std::string cmd = std::string(KINEDEX_BINARY) + " " + args + " 2>" + err.string();
    FILE* p = ::popen(cmd.c_str(), "r");
    CliRun r;
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int st = ::pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    std::ifstream in(err);
    r.err.assign(std::istreambuf_iterator<char>(in), {});
    fs::remove(err);
    return r;
}

IndexedMotion indexed_motion(const Motion& motion, const std::string& name) {
    const RigMap rig = map_rig(motion.skeleton, "sim");
    IndexedMotion m{compute_poses(motion, rig), rest_body_units(motion.skeleton, rig), {}};
    m.features = {{name, motion.frames, motion.fps},
                  compute_features(m.poses, m.units),
                  compute_template_features(m.poses, m.units),
                  {},
                  compute_direction_features(m.poses, m.units)};
    return m;
}

Pattern learn_marked(const std::string& name, const std::vector<ClipColumns>& columns,
                     const std::vector<std::pair<std::string, bool>>& who, LearnChoice& choice) {
    assert(columns.size() == who.size());
    std::vector<LearnClip> examples, negatives;
    for (std::size_t i = 0; i < columns.size(); ++i)
        (who[i].second ? examples : negatives).push_back({&columns[i], who[i].first});
    Pattern pattern;
    LearnTemplateJob job;
    job.name = name;
    job.examples = examples;
    job.negatives = negatives;
    job.pattern = &pattern;
    job.choice = &choice;
    job.Run();
    return pattern;
}

}  // namespace kinedex::test
