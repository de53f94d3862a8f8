// A 5x7 bitmap font for labels in the PNG pictures (lower-case letters, digits, a few signs).
#pragma once
#include <array>
#include <cstdint>

namespace kinedex::cli {

// Seven rows of five bits (bit 4 = leftmost column); all zero for characters it lacks.
std::array<std::uint8_t, 7> glyph(char c);

}  // namespace kinedex::cli
