#include "tests/socket_waits.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace kinedex::test {
namespace {

constexpr auto kPoll = std::chrono::milliseconds(2);
// A loopback datagram may reach its socket a moment after the sender's call returned (the
// kernel's network work deferred to its ksoftirqd thread under load): "all read" must hold
// this long, over several looks, before it is believed.
constexpr auto kSettle = std::chrono::milliseconds(20);
constexpr int kSettleLooks = 3;

// "  12: 0100007F:A1B2 00000000:0000 07 00000000:00000012 00:00000000 00000000  1000 0 4242 2 ... 0"
void read_table(const char* path, std::vector<SocketRow>& out) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
        std::istringstream f(line);
        std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout;
        SocketRow r;
        if (!(f >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >> timeout >> r.inode))
            continue;
        const auto colon = local.rfind(':'), queue_colon = queues.find(':');
        if (colon == std::string::npos || queue_colon == std::string::npos) continue;
        r.local_port = std::stoi(local.substr(colon + 1), nullptr, 16);
        r.state = std::stoi(state, nullptr, 16);
        r.rx_queue = std::stoll(queues.substr(queue_colon + 1), nullptr, 16);
        std::string refs, pointer;
        if (f >> refs >> pointer >> r.drops) {
        } else {
            r.drops = 0;  // TCP rows have no drops column
        }
        out.push_back(r);
    }
}

template <class Condition>
bool poll_until(Condition&& holds, std::chrono::milliseconds patience) {
    for (const auto until = std::chrono::steady_clock::now() + patience;;) {
        if (holds()) return true;
        if (std::chrono::steady_clock::now() >= until) return false;
        std::this_thread::sleep_for(kPoll);
    }
}

// The inodes of the sockets process `pid` has open ("socket:[INODE]" in /proc/PID/fd).
std::vector<std::uint64_t> socket_inodes(pid_t pid) {
    std::vector<std::uint64_t> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
        const std::string target = std::filesystem::read_symlink(e.path(), ec).string();
        if (!ec && target.rfind("socket:[", 0) == 0) out.push_back(std::stoull(target.substr(8)));
    }
    return out;
}

}  // namespace

std::vector<SocketRow> socket_rows(int type) {
    std::vector<SocketRow> out;
    read_table(type == SOCK_STREAM ? "/proc/net/tcp" : "/proc/net/udp", out);
    read_table(type == SOCK_STREAM ? "/proc/net/tcp6" : "/proc/net/udp6", out);
    return out;
}

bool wait_until_bound(int port, int type, std::chrono::milliseconds patience) {
    constexpr int kListening = 0x0A;
    return poll_until(
        [&] {
            const auto rows = socket_rows(type);
            return std::any_of(rows.begin(), rows.end(), [&](const SocketRow& r) {
                return r.local_port == port && (type != SOCK_STREAM || r.state == kListening);
            });
        },
        patience);
}

bool wait_until_read(pid_t pid, std::chrono::milliseconds patience) {
    auto all_read = [&] {
        const std::vector<std::uint64_t> mine = socket_inodes(pid);
        for (int type : {SOCK_DGRAM, SOCK_STREAM})
            for (const SocketRow& r : socket_rows(type))
                if (r.rx_queue > 0 && std::find(mine.begin(), mine.end(), r.inode) != mine.end()) return false;
        return true;
    };
    std::chrono::steady_clock::time_point since{};
    int looks = 0;
    return poll_until(
        [&] {
            if (!all_read()) return looks = 0, false;
            if (looks++ == 0) since = std::chrono::steady_clock::now();
            return looks >= kSettleLooks && std::chrono::steady_clock::now() - since >= kSettle;
        },
        patience);
}

bool wait_until_port_read(int port, std::chrono::milliseconds patience) {
    return poll_until(
        [&] {
            const auto rows = socket_rows(SOCK_DGRAM);
            return std::none_of(rows.begin(), rows.end(),
                                [&](const SocketRow& r) { return r.local_port == port && r.rx_queue > 0; });
        },
        patience);
}

}  // namespace kinedex::test
