#pragma once
// Big-endian reads of network byte order (OSC's and MVN's fields), shared by the decoders.

#include <cstdint>

namespace kinedex::drivers::detail {

// The 32-bit unsigned integer at p, most significant byte first (p has 4 bytes).
inline std::uint32_t be32(const std::uint8_t* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

}  // namespace kinedex::drivers::detail
