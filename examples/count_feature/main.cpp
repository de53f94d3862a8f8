// docs/embedding.md's offline example: reads a motion file, computes the 31 relational
// features of every frame and counts the frames where one of them holds.
//   count_feature MOTION.bvh|MOTION.amc FEATURE
#include <cstdio>
#include <kinedex/core/offline/error.hpp>          // InputError
#include <kinedex/core/offline/motion_file.hpp>    // load_motion
#include <kinedex/core/offline/poses.hpp>          // compute_features
#include <kinedex/core/runtime/feature_names.hpp>  // find_feature, FrameCodes
#include <optional>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s MOTION FEATURE\n", argv[0]);
        return 2;
    }
    // A feature by its name (kinedex features --help lists them): its set and its bit.
    const std::optional<kinedex::FeatureRef> feature = kinedex::find_feature(argv[2]);
    if (!feature) {
        std::fprintf(stderr, "count_feature: no feature '%s'\n", argv[2]);
        return 2;
    }
    try {
        // The motion, its rig mapped and its poses computed (an AMC file finds its ASF).
        const kinedex::LoadedMotion m = kinedex::load_motion(argv[1]);
        // One FrameCodes per frame: a code per feature set, feature k of a set is bit k.
        const std::vector<kinedex::FrameCodes> codes = kinedex::compute_features(m.poses, m.units);
        long on = 0;
        for (const kinedex::FrameCodes& c : codes) on += (c[static_cast<int>(feature->set)] >> feature->bit) & 1;
        std::printf("%s: %ld of %zu frames\n", argv[2], on, codes.size());
        return 0;
    } catch (const kinedex::InputError& e) {
        std::fprintf(stderr, "count_feature: %s\n", e.what());
        return 1;
    }
}
