// The kinedex suit's USB identity (pid.codes open-source vendor 0x1209) and device URIs.
#pragma once
#include <cstdint>
#include <string>

namespace kinedex::drivers {

inline constexpr std::uint16_t kVendorId = 0x1209;
inline constexpr std::uint16_t kProductId = 0x4B44;

struct DeviceUri {
    std::string scheme;  // hid, usb, sim, file
    std::uint16_t vid = kVendorId, pid = kProductId;
    std::string serial;  // hid/usb, optional
    std::string path;    // sim/file
    std::string query;   // sim: drop=P&corrupt=P&...
};
// hid:VID:PID[:SERIAL] (hex), usb:VID:PID[:SERIAL], sim:PATH[?k=v&...], file:PATH.
// Throws std::invalid_argument naming what is wrong.
DeviceUri parse_device_uri(const std::string& uri);

}  // namespace kinedex::drivers
