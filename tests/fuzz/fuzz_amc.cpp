// AMC with its skeleton: the input is an ASF text, a line "#%AMC", then an AMC text (so
// the fuzzer explores both). Any bytes give a motion whose channels fill its frames, or an
// InputError.
#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/error.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kinedex;
    const std::string_view all = fuzz::text_of(data, size);
    constexpr std::string_view kSplit = "\n#%AMC\n";
    const std::size_t at = all.find(kSplit);
    if (at == std::string_view::npos) return 0;
    try {
        const Skeleton sk = parse_asf("f.asf", all.substr(0, at + 1));
        const Motion m = parse_amc("f.amc", all.substr(at + kSplit.size()), sk);
        if (m.channels.size() != static_cast<std::size_t>(m.frames) * static_cast<std::size_t>(sk.channel_count))
            fuzz::property_failed("channels do not fill the frames");
    } catch (const InputError&) {
    }
    return 0;
}
