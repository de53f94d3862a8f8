// ASF: any bytes give a skeleton (parents before children, channels in range) or an
// InputError.
#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/error.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kinedex;
    try {
        const Skeleton sk = parse_asf("f.asf", fuzz::text_of(data, size));
        for (std::size_t i = 0; i < sk.nodes.size(); ++i) {
            const SkeletonNode& n = sk.nodes[i];
            if (n.parent >= static_cast<int>(i) || (i > 0 && n.parent < 0))
                fuzz::property_failed("a parent after its child");
            if (n.first_channel < 0 || n.first_channel + n.channel_count > sk.channel_count)
                fuzz::property_failed("a channel outside the frame");
        }
    } catch (const InputError&) {
    }
    return 0;
}
