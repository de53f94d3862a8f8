#include "kinedex/drivers/sender_address.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <charconv>
#include <cstring>
#include <stdexcept>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex::drivers {
namespace {

bool is_v4_mapped(const std::uint8_t* a) {
    static constexpr std::uint8_t kPrefix[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff};
    return std::memcmp(a, kPrefix, 12) == 0;
}

bool loopback(const SenderAddress& a) {
    if (a.family == 4) return a.ip[0] == 127;
    static constexpr std::array<std::uint8_t, 16> kV6Loopback = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
    return a.family == 6 && a.ip == kV6Loopback;
}

}  // namespace

std::string SenderAddress::text() const {
    char host[INET6_ADDRSTRLEN] = "?";
    if (family == 4 || family == 6) ::inet_ntop(family == 4 ? AF_INET : AF_INET6, ip.data(), host, sizeof host);
    if (port == 0) return host;
    return family == 6 ? fmt::format("[{}]:{}", host, port) : fmt::format("{}:{}", host, port);
}

SenderAddress sender_address_of(const void* sockaddr, std::size_t size) {
    SenderAddress a;
    sa_family_t family = AF_UNSPEC;
    if (size >= sizeof family)
        std::memcpy(&family, static_cast<const char*>(sockaddr) + offsetof(sockaddr_in, sin_family), sizeof family);
    if (family == AF_INET && size >= sizeof(sockaddr_in)) {
        sockaddr_in in{};
        std::memcpy(&in, sockaddr, sizeof in);
        a.family = 4;
        std::memcpy(a.ip.data(), &in.sin_addr, 4);
        a.port = ntohs(in.sin_port);
    } else if (family == AF_INET6 && size >= sizeof(sockaddr_in6)) {
        sockaddr_in6 in{};
        std::memcpy(&in, sockaddr, sizeof in);
        const auto* bytes = reinterpret_cast<const std::uint8_t*>(&in.sin6_addr);
        if (is_v4_mapped(bytes)) {
            a.family = 4;
            std::memcpy(a.ip.data(), bytes + 12, 4);
        } else {
            a.family = 6;
            std::memcpy(a.ip.data(), bytes, 16);
        }
        a.port = ntohs(in.sin6_port);
    }
    return a;
}

SenderAddress parse_sender_address(const std::string& text, const std::string& what) {
    std::string host = text, port;
    if (!text.empty() && text[0] == '[') {
        const auto close = text.find(']');
        if (close == std::string::npos) throw Error(what + " '" + text + "': no ']' after the address");
        host = text.substr(1, close - 1);
        if (close + 1 < text.size()) {
            if (text[close + 1] != ':') throw Error(what + " '" + text + "': expected [ADDRESS]:PORT");
            port = text.substr(close + 2);
        }
    } else if (const auto colon = text.find(':');
               colon != std::string::npos && text.find(':', colon + 1) == std::string::npos) {
        host = text.substr(0, colon);  // one colon: IPv4 and a port; more: a bare IPv6 address
        port = text.substr(colon + 1);
    }
    SenderAddress a;
    if (::inet_pton(AF_INET, host.c_str(), a.ip.data()) == 1) {
        a.family = 4;
    } else if (::inet_pton(AF_INET6, host.c_str(), a.ip.data()) == 1) {
        a.family = 6;
        if (is_v4_mapped(a.ip.data())) {
            std::memmove(a.ip.data(), a.ip.data() + 12, 4);
            std::memset(a.ip.data() + 4, 0, 12);
            a.family = 4;
        }
    } else {
        throw Error(what + " '" + text + "': '" + host + "' is not a numeric IPv4 or IPv6 address");
    }
    if (!port.empty() || (text.size() > host.size() && text.back() == ':')) {
        int p = -1;
        const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
        if (ec != std::errc() || end != port.data() + port.size() || p < 1 || p > 65535)
            throw Error(what + " '" + text + "': '" + port + "' is not a port (1-65535)");
        a.port = p;
    }
    return a;
}

bool sender_matches(const SenderAddress& pattern, const SenderAddress& from) {
    return pattern.family == from.family && pattern.ip == from.ip && (pattern.port == 0 || pattern.port == from.port);
}

bool is_loopback_host(const std::string& host) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_flags = AI_PASSIVE;
    addrinfo* out = nullptr;
    if (::getaddrinfo(host.empty() ? nullptr : host.c_str(), "0", &hints, &out) != 0) return false;
    bool all = out != nullptr;
    for (const addrinfo* a = out; a; a = a->ai_next)
        all = all && loopback(sender_address_of(a->ai_addr, a->ai_addrlen));
    ::freeaddrinfo(out);
    return all;
}

}  // namespace kinedex::drivers
