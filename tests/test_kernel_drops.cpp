// Datagrams the kernel drops at a source's socket (its receive buffer full: the reader fell
// behind) are counted (SO_RXQ_OVFL), over loopback with a real socket: a burst sent while
// nothing reads, then read, gives kernel_dropped = sent - received exactly.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>
#include <vector>

#include "kinedex/drivers/net.hpp"
#include "kinedex/drivers/vmc_source.hpp"
#include "kinedex/sim/udp_sender.hpp"
#include "kinedex/sim/vmc_performer.hpp"
#include "tests/live_fixtures.hpp"
#include "tests/socket_waits.hpp"

namespace kinedex::test {
namespace {

using namespace std::chrono_literals;

// What the kernel's own table says this socket dropped (/proc/net/udp's last column).
std::int64_t table_drops(int port) {
    for (const SocketRow& r : socket_rows(SOCK_DGRAM))
        if (r.local_port == port) return r.drops;
    return -1;
}

// Every datagram waiting at `socket`, read: how many.
int read_all(drivers::UdpReceiver& socket) {
    std::vector<std::uint8_t> buf(2048);
    bool truncated = false;
    drivers::SenderAddress from;
    int got = 0;
    while (socket.receive_from(buf.data(), buf.size(), 0, truncated, from) > 0) ++got;
    return got;
}

TEST(KernelDrops, ABurstIntoAFullBufferIsCountedAsSentLessReceived) {
    drivers::UdpReceiver socket("127.0.0.1", 0, 4096);  // a few datagrams' room
    sim::UdpSender sender("127.0.0.1", socket.port());
    const std::vector<std::uint8_t> datagram(200, 0x5a);
    int sent = 0, received = 0;
    for (int i = 0; i < 300; ++i) sent += sender.send(datagram);  // nothing reads meanwhile
    received += read_all(socket);
    ASSERT_GT(received, 0);
    ASSERT_LT(received, sent) << "the buffer held them all: nothing to count";
    // A datagram tells the drops before it was queued: the burst's show with the next one.
    EXPECT_EQ(socket.kernel_dropped(), 0);
    sent += sender.send(datagram);
    received += read_all(socket);
    EXPECT_EQ(socket.kernel_dropped(), sent - received);
    EXPECT_EQ(socket.kernel_dropped(), table_drops(socket.port())) << "the kernel's own count of this socket";
    std::printf("a 4 KB buffer: %d sent, %d received, %lld counted dropped\n", sent, received,
                static_cast<long long>(socket.kernel_dropped()));
    // Read as they come, nothing more is lost or counted.
    for (int i = 0; i < 50; ++i) {
        sent += sender.send(datagram);
        received += read_all(socket);
    }
    EXPECT_EQ(socket.kernel_dropped(), sent - received);
}

TEST(KernelDrops, NothingLostIsNothingCounted) {
    drivers::UdpReceiver socket("127.0.0.1", 0);
    sim::UdpSender sender("127.0.0.1", socket.port());
    const std::vector<std::uint8_t> datagram(200, 0x5a);
    int sent = 0;
    for (int i = 0; i < 100; ++i) sent += sender.send(datagram);
    EXPECT_EQ(read_all(socket), sent);
    EXPECT_EQ(socket.kernel_dropped(), 0);
}

// A VMC source held up (opened, not yet running: nothing reads its socket) while its sender
// goes on: what the kernel dropped is the source's kernel_dropped, beside the packets it got.
TEST(KernelDrops, ASourceHeldUpCountsWhatTheKernelDropped) {
    drivers::VmcOptions options;
    options.port = 0;
    options.fps = 120;
    drivers::VmcSource source(options);
    sim::UdpSender sender("127.0.0.1", source.port());
    const sim::VmcFramePoses pose = unity_t_pose();
    std::int64_t sent = sender.send(sim::vmc_frame_bundle(pose, 10));
    source.wait_for_sender({});
    // The socket's buffer (UdpReceiver::kReceiveBufferBytes, doubled by the kernel) holds
    // fewer than a thousand frames of this size.
    for (int i = 1; i <= 3000; ++i) sent += sender.send(sim::vmc_frame_bundle(pose, 10 + i / 120.0));
    CapturePort port;
    std::stop_source stop;
    std::jthread runner([&] { source.run(port, stop.get_token()); });
    ASSERT_TRUE(wait_until_port_read(source.port()));
    sent += sender.send(sim::vmc_frame_bundle(pose, 10 + 3001 / 120.0));  // tells the burst's drops
    ASSERT_TRUE(wait_until_port_read(source.port()));
    stop.request_stop();
    runner.join();
    const std::int64_t packets = counter(source, "packets"), dropped = counter(source, "kernel_dropped");
    EXPECT_GT(dropped, 0);
    EXPECT_EQ(dropped, sent - packets);
    EXPECT_EQ(dropped, table_drops(source.port()));
    std::printf("a VMC source held up: %lld frames sent, %lld packets read, %lld counted dropped\n",
                static_cast<long long>(sent), static_cast<long long>(packets), static_cast<long long>(dropped));
}

}  // namespace
}  // namespace kinedex::test
