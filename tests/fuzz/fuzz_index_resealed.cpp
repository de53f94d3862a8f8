// Index files with their checksums made right: the input is read as the documented layout
// (core/offline/index_file.hpp), its magic, version, section count and every CRC set to
// what they should be, so that mutations get past the checksums to the consistency checks.
#include <zlib.h>

#include <cstring>
#include <string>

#include "kinedex/core/offline/error.hpp"
#include "tests/fuzz/index_property.hpp"

namespace {

std::uint32_t crc_of(const char* p, std::size_t n) {
    return static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(p), static_cast<uInt>(n)));
}

void put_u32(std::string& s, std::size_t at, std::uint32_t v) {
    std::memcpy(s.data() + at, &v, 4);
}

std::string resealed(std::string_view in) {
    constexpr std::size_t kHeader = 20, kSection = 20;
    std::string s(in);
    if (s.size() < kHeader) s.resize(kHeader, '\0');
    std::memcpy(s.data(), "KINEDEX\n", 8);
    put_u32(s, 8, kinedex::kIndexFormatVersion);
    std::size_t at = kHeader;
    std::uint32_t count = 0;
    while (at + kSection <= s.size()) {
        std::uint64_t len;
        std::memcpy(&len, s.data() + at + 4, 8);
        const std::size_t room = s.size() - at - kSection;
        if (len > room) {
            len = room;
            std::memcpy(s.data() + at + 4, &len, 8);
        }
        put_u32(s, at + 12, crc_of(s.data() + at + kSection, static_cast<std::size_t>(len)));
        put_u32(s, at + 16, crc_of(s.data() + at, 16));
        at += kSection + static_cast<std::size_t>(len);
        ++count;
    }
    s.resize(at);
    put_u32(s, 12, count);
    put_u32(s, 16, crc_of(s.data(), 16));
    return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kinedex;
    try {
        fuzz::check_index(decode_index("f.kdx", resealed(fuzz::text_of(data, size))));
    } catch (const InputError&) {
    }
    return 0;
}
