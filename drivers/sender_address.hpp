// The address a datagram came from, held as numbers: the per-datagram path compares it to
// the stream's sender without allocating, and it is written out for people only when an
// event names it. Also: whether a listener's address is reachable from the network.
#pragma once
#include <array>
#include <cstdint>
#include <string>

namespace kinedex::drivers {

struct SenderAddress {
    int family = 0;                     // 4 or 6; 0: none
    std::array<std::uint8_t, 16> ip{};  // IPv4 in the first 4 bytes (an IPv4-mapped IPv6 address as IPv4)
    int port = 0;                       // in a pattern (?sender=), 0: any port
    bool empty() const { return family == 0; }
    bool operator==(const SenderAddress&) const = default;
    // "127.0.0.1:5000", "[::1]:5000" (without ":PORT" when port is 0).
    std::string text() const;
};

// From a sockaddr (sockaddr_in or sockaddr_in6) of `size` bytes; empty for another family.
SenderAddress sender_address_of(const void* sockaddr, std::size_t size);
// "ADDRESS", "ADDRESS:PORT", "V6" or "[V6]:PORT", numeric; throws Error
// naming `what`.
SenderAddress parse_sender_address(const std::string& text, const std::string& what);
// A datagram from `from` is the `pattern`'s: the same address, and port, unless the
// pattern's port is 0.
bool sender_matches(const SenderAddress& pattern, const SenderAddress& from);
// Whether the listener on `host` hears only this computer: it resolves to loopback
// addresses only (127.0.0.0/8, ::1). "0.0.0.0", "::" and a LAN address do not.
bool is_loopback_host(const std::string& host);

}  // namespace kinedex::drivers
