#include "kinedex/drivers/usb_ids.hpp"

#include <charconv>
#include <cstdio>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex::drivers {

namespace {
std::uint16_t hex16(const std::string& s, const std::string& uri) {
    unsigned v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, 16);
    if (ec != std::errc() || p != s.data() + s.size() || v > 0xFFFF || s.empty())
        throw Error("device URI '" + uri + "': '" + s + "' is not a hexadecimal USB id");
    return static_cast<std::uint16_t>(v);
}
}  // namespace

std::string device_uri(const char* scheme, std::uint16_t vid, std::uint16_t pid, const std::string& serial) {
    char b[32];
    std::snprintf(b, sizeof b, "%s:%04x:%04x", scheme, vid, pid);
    return std::string(b) + (serial.empty() ? "" : ":" + serial);
}

DeviceUri parse_device_uri(const std::string& uri) {
    DeviceUri d;
    const auto colon = uri.find(':');
    if (colon == std::string::npos)
        throw Error("device URI '" + uri + "' has no scheme (hid:, usb:, sim:, file:, vmc:, axis:, axis+udp:)");
    d.scheme = uri.substr(0, colon);
    const std::string rest = uri.substr(colon + 1);
    if (d.scheme == "hid" || d.scheme == "usb") {
        const auto c1 = rest.find(':');
        if (c1 == std::string::npos)
            throw Error("device URI '" + uri + "': expected " + d.scheme + ":VID:PID[:SERIAL]");
        const auto c2 = rest.find(':', c1 + 1);
        d.vid = hex16(rest.substr(0, c1), uri);
        d.pid = hex16(rest.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1), uri);
        if (c2 != std::string::npos) d.serial = rest.substr(c2 + 1);
    } else if (d.scheme == "sim" || d.scheme == "file") {
        const auto q = rest.find('?');
        d.path = rest.substr(0, q);
        if (q != std::string::npos) d.query = rest.substr(q + 1);
        if (d.path.empty()) throw Error("device URI '" + uri + "' names no file");
    } else {
        throw Error("device URI '" + uri + "': unknown scheme '" + d.scheme +
                    "' (hid, usb, sim, file, vmc, axis, axis+udp)");
    }
    return d;
}

}  // namespace kinedex::drivers
