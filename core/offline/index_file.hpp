// The index file (.kdx): magic, format version, then checksummed sections; written
// atomically. Segment tables are stored as variable-length (length, code) pairs; the
// inverted lists are derived from them on load, so the file holds each segment once.
// Every byte is under a checksum, and a file whose checksums hold is still checked for
// consistency (each count against the others and against the bounds below) before
// anything is allocated from it.
//
//   "KINEDEX\n"  u32 version  u32 section count  u32 CRC-32 of the 16 bytes before
//   section: u32 tag, u64 payload length, u32 CRC-32 of the payload,
//            u32 CRC-32 of the section's 16 bytes before it, payload
//   tags: 'MOTN' motion table (first); 'SEG0'..'SEG2' segment tables of lower, upper,
//         mixed; 'TPL1' runs of the 39-feature set (optional); 'DIR1' runs of the twelve
//         direction features, in TPL1's encoding (optional); 'HND1' runs of the eight
//         hand levels and motions of gestures20 (Index::hands), in TPL1's encoding
//         (optional); 'GAI1' runs of the three gait features of gait11 (Index::gait), in
//         TPL1's encoding (optional); 'STP1' runs of quick steps, which gait12 adds to
//         gait11 (Index::steps), in TPL1's encoding (optional); 'SWG1' runs of the two
//         forearm swings, which gestures22 adds to gestures20 (Index::swings), in TPL1's
//         encoding (optional); each tag at most once; readers skip tags they do not know
// A new optional section keeps the version: a file without it is still read (what needs
// it says to rebuild), and an older reader skips it. The version changes when a section
// every reader needs changes its layout, and a reader refuses any other version.
#pragma once
#include <string>

#include "kinedex/core/offline/index.hpp"

namespace kinedex {

inline constexpr std::uint32_t kIndexFormatVersion = 2;
// The longest motion an index holds (77 h at 120 Hz): a bound on what a file may make a
// reader allocate for one motion's frames.
inline constexpr std::int32_t kMaxIndexedFrames = 1 << 25;
inline constexpr double kMaxIndexedFps = 100000.0;

// Throws InputError for a motion the format cannot hold (more than kMaxIndexedFrames
// frames, a rate that is not finite and positive).
std::string encode_index(const Index& index);
// Throws InputError naming `path` and the byte offset on a wrong magic or version, a bad
// checksum, a truncated, repeated or malformed section, or counts that disagree.
Index decode_index(const std::string& path, std::string_view bytes);

// Atomically (core/offline/atomic_file.hpp).
void write_index(const std::string& path, const Index& index);
Index read_index(const std::string& path);

// Bytes of each set's section in an encoded index (for `info`).
std::array<std::size_t, kSetCount> set_section_bytes(const Index& index);
std::size_t template_section_bytes(const Index& index);   // 0 without the section
std::size_t direction_section_bytes(const Index& index);  // DIR1's, 0 without it
std::size_t hand_section_bytes(const Index& index);       // HND1's, 0 without it
std::size_t gait_section_bytes(const Index& index);       // GAI1's, 0 without it
std::size_t step_section_bytes(const Index& index);       // STP1's, 0 without it
std::size_t swing_section_bytes(const Index& index);      // SWG1's, 0 without it

}  // namespace kinedex
