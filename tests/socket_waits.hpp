// Waiting for what a live test needs, not for a fixed time: a listener's port bound, a
// receiver's sockets read to the end. Each polls the kernel's socket tables
// (/proc/net/udp, udp6, tcp, tcp6) until the condition holds or its patience runs out, so
// a test is as quick as the machine allows and does not fail when the machine is slow.
#pragma once
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <vector>

namespace kinedex::test {

// One row of the kernel's socket tables.
struct SocketRow {
    int local_port = 0;
    int state = 0;              // TCP: 0x0A is listening; UDP: 0x07, or 0x01 once connected
    std::int64_t rx_queue = 0;  // bytes received and not yet read
    std::uint64_t inode = 0;
    std::int64_t drops = 0;  // UDP: datagrams the kernel dropped at the socket
};
// The IPv4 and IPv6 rows of `type` (SOCK_DGRAM or SOCK_STREAM).
std::vector<SocketRow> socket_rows(int type);

// Until a socket of `type` is bound to `port` (a TCP one listening); false when `patience`
// passed first.
bool wait_until_bound(int port, int type, std::chrono::milliseconds patience = std::chrono::seconds(20));

// Until every UDP and TCP socket of process `pid` has had nothing left to read for 20 ms
// (what a sender that has ended sent is all taken in); false when `patience` passed first.
bool wait_until_read(pid_t pid, std::chrono::milliseconds patience = std::chrono::seconds(20));

// Until the UDP sockets bound to `port` have nothing left to read; false when `patience`
// passed first.
bool wait_until_port_read(int port, std::chrono::milliseconds patience = std::chrono::seconds(20));

}  // namespace kinedex::test
