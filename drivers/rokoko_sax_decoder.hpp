// The Rokoko Studio decoder before simdjson (nlohmann-json's SAX parser), kept while the
// simdjson decoder (rokoko_decoder.hpp) is compared with it (tests/test_rokoko_compare.cpp,
// bench BM_RokokoSaxDecodeFrame); to be removed.
#pragma once
#include "kinedex/drivers/rokoko_decoder.hpp"

namespace kinedex::drivers {

class RokokoSaxDecoder : public RokokoLimits {
public:
    using Listener = RokokoDecoder::Listener;
    // actor: the name of the one to follow; empty: the first heard. Longer names than
    // RokokoPose::kMaxNameBytes are never followed.
    explicit RokokoSaxDecoder(Listener& listener, std::string_view actor = {});
    // One datagram: a fault (counted) when it was refused, with the byte offset, the field
    // ("scene.actors", "version", a joint's name ...) and its part ("position.x" ... or "");
    // none when it was taken or read past.
    Fault feed(std::span<const std::uint8_t> datagram);
    // The actor followed; empty until one is heard (without one asked for).
    const char* actor() const { return followed_.data(); }
    // A new sender: without one asked for, the next actor heard is followed.
    void restart();
    const RokokoCounters& counters() const { return counters_; }

    class Reader;  // the SAX handler (rokoko_decoder.cpp)

private:
    Listener& listener_;
    std::array<char, RokokoPose::kMaxNameBytes + 1> requested_{};
    std::array<char, RokokoPose::kMaxNameBytes + 1> followed_{};
    RokokoCounters counters_;
    RokokoPose chosen_;   // the followed actor's pose in the datagram being read
    RokokoPose current_;  // the actor being read
};

}  // namespace kinedex::drivers
