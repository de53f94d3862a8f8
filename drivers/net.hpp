// The sockets the network sources read: a UDP socket bound to one address (loopback
// unless the user names another), and a TCP connection to a sender. Reads wait at most a
// given time, so that a source can notice a stop request and a silent sender.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

#include "kinedex/core/runtime/error.hpp"
#include "kinedex/drivers/sender_address.hpp"

namespace kinedex::drivers {

// "HOST:PORT", "PORT" (then default_host) or "[V6]:PORT"; throws Error naming `what`.
struct HostPort {
    std::string host;
    int port = 0;
};
HostPort parse_host_port(const std::string& text, const std::string& default_host, const std::string& what);

class UdpReceiver {
public:
    // What the socket asks the kernel to buffer (SO_RCVBUF; the kernel caps it at
    // net.core.rmem_max and doubles it for its own bookkeeping).
    static constexpr int kReceiveBufferBytes = 1 << 20;
    // Binds host:port (port 0: a free one); throws Error with the reason.
    UdpReceiver(const std::string& host, int port, int receive_buffer_bytes = kReceiveBufferBytes);
    ~UdpReceiver();
    UdpReceiver(const UdpReceiver&) = delete;
    UdpReceiver& operator=(const UdpReceiver&) = delete;
    int port() const { return port_; }
    // One datagram into buf: its size, 0 when none came within timeout_ms, -1 on error.
    // `truncated` is set when it was longer than capacity; `new_sender` names the sender
    // when it is another than the last datagram's (and is left alone otherwise).
    int receive(std::uint8_t* buf, std::size_t capacity, int timeout_ms, bool& truncated, std::string& new_sender);
    // As receive, with the address of every datagram in `from` (no allocation): for a
    // source that takes one sender's datagrams only.
    int receive_from(std::uint8_t* buf, std::size_t capacity, int timeout_ms, bool& truncated, SenderAddress& from);
    // A datagram to `to` from this socket (a client's requests to its server, whose answers
    // come back here); false when it could not be sent. No allocation.
    bool send_to(const std::uint8_t* data, std::size_t size, const SenderAddress& to);
    // Joins the IPv4 multicast `group` on the interface of `interface_address` (empty: the
    // system's choice); throws Error with the reason.
    void join_multicast(const std::string& group, const std::string& interface_address);
    // Datagrams the kernel dropped at this socket (its receive buffer full: the reader fell
    // behind), known as of the last datagram read: each datagram carries the socket's drop
    // count when it was queued (SO_RXQ_OVFL, socket(7)), so drops after the last one read
    // show with the next. Written by the one thread that reads, read by any (no lock).
    std::int64_t kernel_dropped() const { return kernel_dropped_.load(std::memory_order_relaxed); }

private:
    // Adds the drops since the last datagram read to kernel_dropped_.
    void count_drops(std::uint32_t drop_count);

    int fd_ = -1;
    int port_ = 0;
    std::uint32_t drop_count_ = 0;  // the socket's drop count in the last datagram read
    std::atomic<std::int64_t> kernel_dropped_{0};
    unsigned char last_from_[128] = {};
    unsigned last_from_size_ = 0;
};

// The first address host:port resolves to for UDP (a server's, for a client that sends it
// requests); throws Error naming `what`.
SenderAddress resolve_udp_address(const std::string& host, int port, const std::string& what);

class TcpConnection {
public:
    TcpConnection() = default;
    ~TcpConnection() { close(); }
    TcpConnection(const TcpConnection&) = delete;
    TcpConnection& operator=(const TcpConnection&) = delete;
    // Throws Error with the reason when no address of host:port took the connection
    // within timeout_ms.
    void connect(const std::string& host, int port, int timeout_ms);
    bool connected() const { return fd_ >= 0; }
    // Bytes read, 0 when none came within timeout_ms, -1 when the peer closed or failed.
    int read(std::uint8_t* buf, std::size_t capacity, int timeout_ms);
    void close();

private:
    int fd_ = -1;
};

}  // namespace kinedex::drivers
