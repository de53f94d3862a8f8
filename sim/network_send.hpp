// The options and counters the network senders (MVN, Rokoko, NatNet) share; each sender's
// own derive from them. play_network (paced_frames.hpp) plays a performance with them.
#pragma once
#include <cstdint>

namespace kinedex::sim {

// What the network senders (MVN, Rokoko, NatNet) share: the pacing and its faults, a
// datagram's chance of being cut short, and the seed of them all.
struct NetworkSendOptions {
    double speed = 1;  // 0: as fast as sent
    bool loop = false;
    double drop = 0;      // probability a frame is not sent
    double reorder = 0;   // probability a frame is held back and sent after the next
    double truncate = 0;  // probability a datagram is cut short (to half: invalid for the receiver)
    std::uint64_t seed = 1;
};
struct NetworkSendCounters {
    std::int64_t frames = 0, dropped = 0, reordered = 0, truncated = 0;
};

}  // namespace kinedex::sim
