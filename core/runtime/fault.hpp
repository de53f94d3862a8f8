// Error's per-frame form: what a decoder of packets, datagrams or frames returns for each
// one it reads (VMC's OSC, Xsens MVN, Rokoko, NatNet), without allocating. It says where
// (the byte offset) and what (a static reason: "truncated", "a value not finite or huge"),
// optionally in which field (a section's or joint's name) and which part of it
// ("position.x"); every text is a string literal, so a fault costs a few words on the
// stack. A decoder counts the fault and returns it; the source keeps the last one for
// its malformed report, and a set-up step that cannot go on turns it into the Error it
// throws (error()). Modelled on ACL's error_result (docs/design.md, "One error type on
// the per-frame path").
#pragma once
#include <cassert>
#include <cstddef>
#include <string>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex {

class Fault {
public:
    // No fault: what a decoder returns for input it took (or read past without a fault).
    constexpr Fault() = default;
    // reason, field and part: string literals (or other text that outlives the fault).
    constexpr Fault(std::size_t offset, const char* reason, const char* field = "", const char* part = "")
        : offset_(offset), reason_(reason), field_(field), part_(part) {}

    // Whether this is a fault (a reason was given).
    constexpr bool failed() const { return reason_ != nullptr; }
    constexpr explicit operator bool() const { return failed(); }

    // The byte offset of what was wrong in the input the decoder was given.
    constexpr std::size_t offset() const { return offset_; }
    // What was wrong; "" when there is no fault.
    constexpr const char* reason() const { return reason_ ? reason_ : ""; }
    // Where it was, or "": a section, a joint ("leftHand"), the datagram.
    constexpr const char* field() const { return field_; }
    // Which part of the field, or "": "position.x", "rotation".
    constexpr const char* part() const { return part_; }

    // The Error a set-up step throws for it (allocates): "WHAT at byte N: REASON", then
    // " (FIELD PART)" when a field is named. The fault must be one (failed()).
    Error error(const std::string& what) const {
        assert(failed());
        std::string m = what + " at byte " + std::to_string(offset_) + ": " + reason();
        if (*field_) {
            m += std::string(" (") + field_;
            if (*part_) m += std::string(" ") + part_;
            m += ")";
        }
        return Error(m);
    }

private:
    std::size_t offset_ = 0;
    const char* reason_ = nullptr;
    const char* field_ = "";
    const char* part_ = "";
};

}  // namespace kinedex
