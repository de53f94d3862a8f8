#include "kinedex/drivers/net.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <memory>

namespace kinedex::drivers {
namespace {

struct AddrInfoFree {
    void operator()(addrinfo* a) const { freeaddrinfo(a); }
};
using AddrInfo = std::unique_ptr<addrinfo, AddrInfoFree>;

AddrInfo resolve(const std::string& host, int port, int socktype, bool passive) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = socktype;
    hints.ai_flags = passive ? AI_PASSIVE : 0;
    addrinfo* out = nullptr;
    const std::string service = std::to_string(port);
    const int rc = getaddrinfo(host.empty() ? nullptr : host.c_str(), service.c_str(), &hints, &out);
    if (rc != 0) throw Error("cannot resolve '" + host + "': " + gai_strerror(rc));
    return AddrInfo(out);
}

bool wait_readable(int fd, int timeout_ms) {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, timeout_ms) > 0;
}

// One datagram, as recvfrom(MSG_TRUNC) would read it, and the socket's drop count when it
// was queued (SO_RXQ_OVFL's ancillary datum; the kernel leaves it out while the count is
// 0, and then drop_count is left alone). No allocation: the control buffer is on the stack.
ssize_t receive_datagram(int fd, std::uint8_t* buf, std::size_t capacity, sockaddr_storage& from, socklen_t& len,
                         std::uint32_t& drop_count) {
    iovec data{buf, capacity};
    alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr m{};
    m.msg_name = &from;
    m.msg_namelen = sizeof from;
    m.msg_iov = &data;
    m.msg_iovlen = 1;
    m.msg_control = control;
    m.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd, &m, MSG_TRUNC);
    if (n < 0) return n;
    len = m.msg_namelen;
    for (cmsghdr* c = CMSG_FIRSTHDR(&m); c; c = CMSG_NXTHDR(&m, c))
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL &&
            c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t)))
            std::memcpy(&drop_count, CMSG_DATA(c), sizeof drop_count);
    return n;
}

}  // namespace

HostPort parse_host_port(const std::string& text, const std::string& default_host, const std::string& what) {
    HostPort out{default_host, 0};
    std::string port = text;
    if (!text.empty() && text[0] == '[') {
        const auto close = text.find(']');
        if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
            throw Error(what + " '" + text + "': expected [ADDRESS]:PORT");
        out.host = text.substr(1, close - 1);
        port = text.substr(close + 2);
    } else if (const auto colon = text.rfind(':'); colon != std::string::npos) {
        out.host = text.substr(0, colon);
        port = text.substr(colon + 1);
        if (out.host.empty()) throw Error(what + " '" + text + "': empty address before the port");
    }
    int p = -1;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
    if (ec != std::errc() || end != port.data() + port.size() || p < 0 || p > 65535)
        throw Error(what + " '" + text + "': '" + port + "' is not a port (0-65535)");
    out.port = p;
    return out;
}

UdpReceiver::UdpReceiver(const std::string& host, int port, int receive_buffer_bytes) {
    assert(receive_buffer_bytes > 0);
    AddrInfo ai = resolve(host, port, SOCK_DGRAM, true);
    fd_ = ::socket(ai->ai_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw Error(std::string("socket: ") + std::strerror(errno));
    if (::bind(fd_, ai->ai_addr, ai->ai_addrlen) != 0) {
        const int e = errno;
        ::close(fd_);
        throw Error("cannot listen on " + host + ":" + std::to_string(port) + " (UDP): " + std::strerror(e) +
                    (e == EADDRINUSE ? " (another program has the port)" : ""));
    }
    // A roomy receive buffer: a fast sender's frames must not be lost while this thread is
    // held up for a moment.
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    // What is lost all the same is counted: every datagram then carries the socket's drops.
    const int on = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
    sockaddr_storage bound{};
    socklen_t len = sizeof bound;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
    port_ = ntohs(bound.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port
                                              : reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
}

UdpReceiver::~UdpReceiver() {
    if (fd_ >= 0) ::close(fd_);
}

int UdpReceiver::receive(std::uint8_t* buf, std::size_t capacity, int timeout_ms, bool& truncated,
                         std::string& new_sender) {
    truncated = false;
    if (!wait_readable(fd_, timeout_ms)) return 0;
    sockaddr_storage from{};
    socklen_t len = 0;
    std::uint32_t drops = drop_count_;
    const ssize_t n = receive_datagram(fd_, buf, capacity, from, len, drops);
    if (n < 0) return errno == EAGAIN || errno == EINTR ? 0 : -1;
    count_drops(drops);
    static_assert(sizeof(sockaddr_storage) <= sizeof last_from_);
    if (len != last_from_size_ || std::memcmp(&from, last_from_, len) != 0) {
        std::memcpy(last_from_, &from, len);
        last_from_size_ = len;
        char host[NI_MAXHOST], serv[NI_MAXSERV];
        if (getnameinfo(reinterpret_cast<sockaddr*>(&from), len, host, sizeof host, serv, sizeof serv,
                        NI_NUMERICHOST | NI_NUMERICSERV) == 0)
            new_sender = std::string(host) + ":" + serv;
    }
    if (static_cast<std::size_t>(n) > capacity) {
        truncated = true;
        return static_cast<int>(capacity);
    }
    return static_cast<int>(n);
}

int UdpReceiver::receive_from(std::uint8_t* buf, std::size_t capacity, int timeout_ms, bool& truncated,
                              SenderAddress& from) {
    truncated = false;
    from = {};
    if (!wait_readable(fd_, timeout_ms)) return 0;
    sockaddr_storage address{};
    socklen_t len = 0;
    std::uint32_t drops = drop_count_;
    const ssize_t n = receive_datagram(fd_, buf, capacity, address, len, drops);
    if (n < 0) return errno == EAGAIN || errno == EINTR ? 0 : -1;
    count_drops(drops);
    from = sender_address_of(&address, len);
    if (static_cast<std::size_t>(n) > capacity) {
        truncated = true;
        return static_cast<int>(capacity);
    }
    return static_cast<int>(n);
}

void UdpReceiver::count_drops(std::uint32_t drop_count) {
    // The kernel's count is of every datagram dropped since the socket was made, modulo 2^32.
    const std::uint32_t since_last = drop_count - drop_count_;
    if (since_last == 0) return;
    drop_count_ = drop_count;
    kernel_dropped_.store(kernel_dropped_.load(std::memory_order_relaxed) + since_last, std::memory_order_relaxed);
}

bool UdpReceiver::send_to(const std::uint8_t* data, std::size_t size, const SenderAddress& to) {
    sockaddr_storage address{};
    socklen_t len = 0;
    sockaddr_storage bound{};
    socklen_t bound_len = sizeof bound;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &bound_len);
    if (to.family == 4 && bound.ss_family == AF_INET) {
        auto* in = reinterpret_cast<sockaddr_in*>(&address);
        in->sin_family = AF_INET;
        in->sin_port = htons(static_cast<std::uint16_t>(to.port));
        std::memcpy(&in->sin_addr, to.ip.data(), 4);
        len = sizeof(sockaddr_in);
    } else {
        auto* in6 = reinterpret_cast<sockaddr_in6*>(&address);
        in6->sin6_family = AF_INET6;
        in6->sin6_port = htons(static_cast<std::uint16_t>(to.port));
        auto* bytes = reinterpret_cast<std::uint8_t*>(&in6->sin6_addr);
        if (to.family == 4) {  // v4-mapped, from a v6 socket
            bytes[10] = bytes[11] = 0xff;
            std::memcpy(bytes + 12, to.ip.data(), 4);
        } else {
            std::memcpy(bytes, to.ip.data(), 16);
        }
        len = sizeof(sockaddr_in6);
    }
    return ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&address), len) == static_cast<ssize_t>(size);
}

void UdpReceiver::join_multicast(const std::string& group, const std::string& interface_address) {
    ip_mreq request{};
    if (::inet_pton(AF_INET, group.c_str(), &request.imr_multiaddr) != 1)
        throw Error("'" + group + "' is not an IPv4 multicast address");
    request.imr_interface.s_addr = htonl(INADDR_ANY);
    if (!interface_address.empty() && ::inet_pton(AF_INET, interface_address.c_str(), &request.imr_interface) != 1)
        throw Error("'" + interface_address + "' is not an IPv4 address");
    if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &request, sizeof request) != 0)
        throw Error("cannot join the multicast group " + group + ": " + std::strerror(errno));
}

SenderAddress resolve_udp_address(const std::string& host, int port, const std::string& what) {
    try {
        AddrInfo ai = resolve(host, port, SOCK_DGRAM, false);
        return sender_address_of(ai->ai_addr, ai->ai_addrlen);
    } catch (const Error& e) {
        throw Error(what + ": " + e.what());
    }
}

void TcpConnection::connect(const std::string& host, int port, int timeout_ms) {
    close();
    AddrInfo ai = resolve(host, port, SOCK_STREAM, false);
    std::string error;
    for (addrinfo* a = ai.get(); a; a = a->ai_next) {
        const int fd = ::socket(a->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        if (fd < 0) continue;
        if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0 && errno != EINPROGRESS) {
            error = std::strerror(errno);
            ::close(fd);
            continue;
        }
        pollfd p{fd, POLLOUT, 0};
        int so_error = ETIMEDOUT;
        socklen_t len = sizeof so_error;
        if (::poll(&p, 1, timeout_ms) > 0) ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so_error, &len);
        if (so_error != 0) {
            error = std::strerror(so_error);
            ::close(fd);
            continue;
        }
        fd_ = fd;
        return;
    }
    throw Error(error.empty() ? "no address to connect to" : error);
}

int TcpConnection::read(std::uint8_t* buf, std::size_t capacity, int timeout_ms) {
    if (fd_ < 0) return -1;
    if (!wait_readable(fd_, timeout_ms)) return 0;
    const ssize_t n = ::recv(fd_, buf, capacity, 0);
    if (n > 0) return static_cast<int>(n);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
    return -1;  // closed by the peer, or failed
}

void TcpConnection::close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
}

}  // namespace kinedex::drivers
