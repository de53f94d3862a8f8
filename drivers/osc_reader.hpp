// OSC 1.0 packets read in place: messages and (nested) bundles, without allocation, for a
// receiver whose every frame is a bundle of some fifty messages. liblo 0.31 (Debian's)
// allocates per message and binds its UDP servers to every interface; docs/design.md has
// the measurement.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "kinedex/core/runtime/fault.hpp"

namespace kinedex::drivers {

// One message: its address, its type tags (without the leading ','), and its arguments
// read in order.
class OscMessage {
public:
    OscMessage(std::string_view address, std::string_view types, std::span<const std::uint8_t> args)
        : address_(address), types_(types), args_(args) {}
    std::string_view address() const { return address_; }
    std::string_view types() const { return types_; }
    // The next argument, which must be of the type asked for (the caller checks types()
    // first); false past the end or on another type.
    bool next_string(std::string_view& out);
    bool next_float(float& out);
    bool next_int(std::int32_t& out);
    // A number of any numeric type (f, i, d, h) as a float: senders type whole numbers as
    // integers (node-osc does by default).
    bool next_number(float& out);
    // Whether the next argument is a number next_number reads.
    bool number_next() const;

private:
    std::string_view address_, types_;
    std::span<const std::uint8_t> args_;
    std::size_t next_type_ = 0, offset_ = 0;
};

class OscVisitor {
public:
    virtual ~OscVisitor() = default;
    virtual void bundle_begin() {}
    virtual void bundle_end() {}
    virtual void message(OscMessage& m) = 0;
};

// Calls the visitor for every element of a packet, in order, when the whole packet is
// well formed (sizes, padding, type tags, nesting at most 8 deep) and returns no fault;
// otherwise calls nothing and returns the first fault (its byte offset and what).
Fault read_osc_packet(std::span<const std::uint8_t> packet, OscVisitor& visitor);

}  // namespace kinedex::drivers
