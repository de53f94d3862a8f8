// Index files as they come: any bytes give an index that satisfies check_index, or an
// InputError.
#include "kinedex/core/offline/error.hpp"
#include "tests/fuzz/index_property.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kinedex;
    try {
        fuzz::check_index(decode_index("f.kdx", fuzz::text_of(data, size)));
    } catch (const InputError&) {
    }
    return 0;
}
