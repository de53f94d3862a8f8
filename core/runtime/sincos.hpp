// Sine and cosine together, written once for a plain float and for a vector of floats
// (GCC/Clang vector extensions), in the same IEEE operations lane by lane: forward
// kinematics runs on blocks of frames offline and on one frame live, and both must agree
// bit for bit (std::sin and a vector library differ in the last bits, and Eigen's vector
// sine hands an array's tail to std::sin, so a value depended on its position).
#pragma once
#include <type_traits>

namespace kinedex {

// Four frames' values of one quantity, one per lane: the SSE width (eight lanes in two
// registers measured slower: docs/design.md).
typedef float FloatLanes __attribute__((vector_size(16)));
typedef int IntLanes __attribute__((vector_size(16)));

template <class F>
using IntLanesFor = std::conditional_t<std::is_same_v<F, float>, int, IntLanes>;

// Rounds toward zero: a conversion to int and back (vectors are passed by reference and
// converted in place: no function returns an AVX-wide vector on a machine without AVX).
template <class F>
inline void to_int(const F& x, IntLanesFor<F>& out) {
    if constexpr (std::is_same_v<F, float>)
        out = static_cast<int>(x);
    else
        out = __builtin_convertvector(x, IntLanes);
}
template <class F>
inline void to_float(const IntLanesFor<F>& x, F& out) {
    if constexpr (std::is_same_v<F, float>)
        out = static_cast<float>(x);
    else
        out = __builtin_convertvector(x, FloatLanes);
}

// F is float or FloatLanes. Cody-Waite reduction by pi/2 (three parts, exact products for
// |x| below about 8e3, ample for joint angles in radians), then the Cephes minimax
// polynomials on [-pi/4, pi/4]; error about 1e-7 absolute. Selects instead of branches.
template <class F>
inline void sincos_float(const F& x, F& s, F& c) {
    constexpr float kTwoOverPi = 0.636619772367581f, kLimit = 1e6f;
    constexpr float kPio2a = 1.5703125f, kPio2b = 4.837512969970703125e-4f, kPio2c = 7.549789948768648e-8f;
    const F zero{}, one = zero + 1.0f;
    F y = x * kTwoOverPi + 0.5f;
    const F limit = zero + kLimit;
    y = y < limit ? y : limit;  // also maps NaN to a finite quadrant
    y = y > -limit ? y : -limit;
    IntLanesFor<F> n;
    F t;
    to_int(y, n);
    to_float(n, t);                        // y rounded toward zero
    const F q = t - (t > y ? one : zero);  // floor(y)
    const F r = ((x - q * kPio2a) - q * kPio2b) - q * kPio2c;
    const F z = r * r;
    const F sr = ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f) * z * r + r;
    const F cr =
        ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f) * z * z - 0.5f * z + 1.0f;
    to_int(q, n);
    n &= 3;  // the quadrant; two's complement makes -1 & 3 == 3
    const F ss = (n & 1) != 0 ? cr : sr, cc = (n & 1) != 0 ? sr : cr;
    s = (n & 2) != 0 ? -ss : ss;
    c = ((n + 1) & 2) != 0 ? -cc : cc;
}

}  // namespace kinedex
