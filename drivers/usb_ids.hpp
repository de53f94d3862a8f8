// The kinedex suit's USB identity (pid.codes open-source vendor 0x1209) and device URIs.
#pragma once
#include <cstdint>
#include <string>

#include "kinedex/firmware_host/transport.hpp"

namespace kinedex::drivers {

inline constexpr std::uint16_t kVendorId = 0x1209;
inline constexpr std::uint16_t kProductId = 0x4B44;

// "hid:1209:4b44" or "usb:1209:4b44:SERIAL".
std::string device_uri(const char* scheme, std::uint16_t vid, std::uint16_t pid, const std::string& serial);

// A transport to one device chosen by USB ids (and serial): what HID and USB share.
class IdentifiedTransport : public proto::Transport {
public:
    IdentifiedTransport(const char* scheme, std::uint16_t vid, std::uint16_t pid, std::string serial)
        : scheme_(scheme), vid_(vid), pid_(pid), serial_(std::move(serial)) {}
    std::string describe() const override { return device_uri(scheme_, vid_, pid_, serial_); }

protected:
    const char* scheme_;
    std::uint16_t vid_, pid_;
    std::string serial_;
};

struct DeviceUri {
    std::string scheme;  // hid, usb, sim, file
    std::uint16_t vid = kVendorId, pid = kProductId;
    std::string serial;  // hid/usb, optional
    std::string path;    // sim/file
    std::string query;   // sim: drop=P&corrupt=P&...
};
// hid:VID:PID[:SERIAL] (hex), usb:VID:PID[:SERIAL], sim:PATH[?k=v&...], file:PATH.
// Throws Error naming what is wrong.
DeviceUri parse_device_uri(const std::string& uri);

}  // namespace kinedex::drivers
