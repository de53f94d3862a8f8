// A byte transport to a device (HID reports, USB bulk, a simulated device): what the
// device source reads the protocol stream from.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex::proto {

class Transport {
public:
    virtual ~Transport() = default;
    // Opens (or reopens after a disconnect); throws Error saying why when the device is
    // absent or cannot be opened.
    virtual void open() = 0;
    virtual void close() = 0;
    // Reads stream bytes: the count, 0 on timeout, -1 when the device went away.
    virtual int read(std::uint8_t* buf, std::size_t capacity, int timeout_ms) = 0;
    // Writes stream bytes (host to device); false when the device went away.
    virtual bool write(const std::uint8_t* data, std::size_t size) = 0;
    virtual std::string describe() const = 0;
};

}  // namespace kinedex::proto
