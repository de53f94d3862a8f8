// BVH: any bytes give a motion or an InputError; the two-piece read, when it takes the
// file, equals the one-pass read.
#include <functional>
#include <span>

#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/error.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kinedex;
    const std::string_view text = fuzz::text_of(data, size);
    // Jobs run one after the other: the pieces' logic without threads.
    const RunJobs serial = [](std::span<const std::function<void()>> jobs) {
        for (const auto& j : jobs) j();
    };
    try {
        const Motion one = parse_bvh("f.bvh", text);
        if (auto two = parse_bvh_in_two_pieces("f.bvh", text, serial)) {
            if (two->frames != one.frames || two->channels.size() != one.channels.size() ||
                !std::equal(one.channels.begin(), one.channels.end(), two->channels.begin()))
                fuzz::property_failed("the two-piece read differs from the one-pass read");
        }
    } catch (const InputError&) {
    }
    return 0;
}
