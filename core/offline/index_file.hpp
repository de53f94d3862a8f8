// The index file (.kdx): magic, format version, then checksummed sections; written
// atomically. Segment tables are stored as variable-length (length, code) pairs; the
// inverted lists are derived from them on load, so the file holds each segment once.
//
//   "KINEDEX\n"  u32 version  u32 section count
//   section: u32 tag, u64 payload length, u32 CRC-32 of the payload, payload
//   tags: 'MOTN' motion table; 'SEG0'..'SEG2' segment tables of lower, upper, mixed;
//         'TPL1' runs of the 39-feature set (optional; readers skip tags they do not know)
#pragma once
#include <string>

#include "core/offline/index.hpp"

namespace kinedex {

inline constexpr std::uint32_t kIndexFormatVersion = 1;

std::string encode_index(const Index& index);
// Throws InputError naming `path` and the byte offset on a wrong magic or version, a bad
// checksum, or a truncated or malformed section.
Index decode_index(const std::string& path, std::string_view bytes);

void write_index(const std::string& path, const Index& index);
Index read_index(const std::string& path);

// Bytes of each set's section in an encoded index (for `info`).
std::array<std::size_t, kSetCount> set_section_bytes(const Index& index);
std::size_t template_section_bytes(const Index& index);  // 0 without the section

}  // namespace kinedex
