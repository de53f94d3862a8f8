// The harnesses' entry point (libFuzzer's), and what a harness does with an input that the
// code under test refuses: nothing (an InputError is the right answer to garbage). A
// property that fails aborts, which libFuzzer and the replay driver both report.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "kinedex/core/runtime/fault.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace kinedex::fuzz {

inline std::string_view text_of(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

// A property that does not hold: a finding.
[[noreturn]] inline void property_failed(const char* what) {
    std::fprintf(stderr, "fuzz property failed: %s\n", what);
    std::abort();
}

// A decoder's answer to one packet of `size` bytes: no fault, or one that says what (a
// reason) at an offset inside the packet or at its end.
inline void check_fault(const Fault& f, std::size_t size, const char* what) {
    if (!f.failed()) return;
    if (f.offset() > size) property_failed(what);
    if (*f.reason() == '\0') property_failed("a fault without a reason");
}

}  // namespace kinedex::fuzz
