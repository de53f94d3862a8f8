// Rokoko Studio's datagrams read in one pass over their bytes, for the common case: JSON of
// Studio's layout with no fault at all (docs/design.md, "Rokoko's own reader"). It reads
// what the general reader (drivers/rokoko_decoder.cpp, simdjson's On-Demand API) reads,
// into the same values bit for bit, and says "not sure" for anything else: a fault of any
// kind, a string with an escape or a byte outside printable ASCII, a number it cannot show
// it converts as the general reader does (json_number.hpp), more than kMaxActors actors,
// nesting as deep as the general reader's bound. The decoder then reads the datagram with
// the general reader, which finds and names the fault. Nothing is delivered or counted
// here: the actors are kept, in order, for the decoder to take as the general reader takes
// them.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "kinedex/drivers/rokoko_decoder.hpp"

namespace kinedex::drivers {

struct RokokoReadActor {
    RokokoPose pose;  // its name, joints and presence (not its time stamp, fps or packet)
    bool has_name = false;
    bool name_fits = false;  // a string of at most RokokoPose::kMaxNameBytes bytes
};

struct RokokoFastRead {
    static constexpr int kMaxActors = 8;
    double fps = 0;  // 0: none sent
    double timestamp = std::numeric_limits<double>::quiet_NaN();
    int actors = 0;
    std::array<RokokoReadActor, kMaxActors> actor;
};

// true: the datagram was read whole into `out`; false: not sure (read it generally).
bool read_rokoko_fast(std::span<const std::uint8_t> datagram, RokokoFastRead& out);

// A joint's rotation as both readers take it: false when x, y, z, w are not within
// kUnitTolerance of unit length, else normalised into q.
inline bool rokoko_unit_rotation(const std::array<float, 4>& xyzw, std::array<float, 4>& q) {
    float n = 0;
    for (int a = 0; a < 4; ++a) n += xyzw[a] * xyzw[a];
    if (!(std::fabs(n - 1) <= RokokoLimits::kUnitTolerance)) return false;
#if defined(__SSE2__)
    // The square root as std::sqrt rounds it (IEEE 754's, correctly rounded), without the
    // library call GCC keeps for errno.
    const float inv = 1.0f / _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(n)));
#else
    const float inv = 1.0f / std::sqrt(n);
#endif
    for (int a = 0; a < 4; ++a) q[a] = xyzw[a] * inv;
    return true;
}

}  // namespace kinedex::drivers
