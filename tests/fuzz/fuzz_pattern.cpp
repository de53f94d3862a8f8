// Pattern files: any bytes give a pattern or an InputError; a pattern read round-trips
// (written and read again, it writes the same file).
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kinedex;
    try {
        const Pattern p = pattern_from_json("f.json", std::string(fuzz::text_of(data, size)));
        const std::string once = pattern_to_json(p);
        const std::string twice = pattern_to_json(pattern_from_json("again.json", once));
        if (once != twice) fuzz::property_failed("a pattern does not round-trip");
    } catch (const InputError&) {
    }
    return 0;
}
