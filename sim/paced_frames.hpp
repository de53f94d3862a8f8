// The playing of a performance over the network the simulated senders share: frames at
// their rate (scaled by `speed`, 0: as fast as sent), each maybe a little late (jitter),
// dropped, or held back and sent after the next (reordered), the whole maybe looped until
// `stop`. The sender turns a frame into its datagrams and sends them.
#pragma once
#include <chrono>
#include <cstdint>
#include <random>
#include <stop_token>
#include <thread>
#include <vector>

#include "kinedex/sim/network_send.hpp"

namespace kinedex::sim {

struct PacingOptions {
    double speed = 1;  // 0: as fast as sent
    bool loop = false;
    double jitter_ms = 0;  // each frame sent up to this much late, uniformly
    double drop = 0;       // probability a frame is not sent
    double reorder = 0;    // probability a frame is held back and sent after the next
};
struct PacingCounters {
    std::int64_t frames = 0, dropped = 0, reordered = 0;
};

using Datagrams = std::vector<std::vector<std::uint8_t>>;

// Plays `frames` frames at `fps`. make(i, sent, t) gives the datagrams of frame i, the
// `sent`-th of the play (loops count on), at t seconds into it; send(datagrams) sends
// them. The draws from `rng` come in a fixed order (jitter, drop, reorder per frame, then
// whatever send draws), so a seed gives one play.
template <class Make, class Send>
PacingCounters play_paced(int frames, double fps, const PacingOptions& o, std::mt19937_64& rng,
                          const std::stop_token& stop, Make&& make, Send&& send) {
    using clock = std::chrono::steady_clock;
    std::uniform_real_distribution<double> unit(0, 1);
    PacingCounters counters;
    Datagrams held;  // a frame kept back, sent after the next
    const auto start = clock::now();
    const double period = 1.0 / fps;
    std::int64_t sent = 0;
    for (int round = 0; !stop.stop_requested() && (round == 0 || o.loop); ++round) {
        for (int i = 0; i < frames && !stop.stop_requested(); ++i, ++sent) {
            const double t = static_cast<double>(sent) * period;
            if (o.speed > 0) {
                const double late = o.jitter_ms > 0 ? unit(rng) * o.jitter_ms * 1e-3 : 0.0;
                std::this_thread::sleep_until(start + std::chrono::duration_cast<clock::duration>(
                                                          std::chrono::duration<double>(t / o.speed + late)));
            }
            if (o.drop > 0 && unit(rng) < o.drop) {
                ++counters.dropped;
                continue;
            }
            Datagrams datagrams = make(i, sent, t);
            ++counters.frames;
            if (held.empty() && o.reorder > 0 && unit(rng) < o.reorder) {
                held = std::move(datagrams);
                ++counters.reordered;
                continue;
            }
            send(datagrams);
            if (!held.empty()) send(held), held.clear();
        }
    }
    if (!held.empty()) send(held);
    return counters;
}

// play_paced for a network sender: its draws from a generator seeded with o.seed, each
// datagram cut short with probability o.truncate (drawn after the frame's pacing draws),
// then given to send_datagram(datagram).
template <class Make, class SendDatagram>
NetworkSendCounters play_network(int frames, double fps, const NetworkSendOptions& o, const std::stop_token& stop,
                                 Make&& make, SendDatagram&& send_datagram) {
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> unit(0, 1);
    NetworkSendCounters counters;
    const PacingCounters c =
        play_paced(frames, fps, {o.speed, o.loop, 0, o.drop, o.reorder}, rng, stop, make, [&](Datagrams& datagrams) {
            for (auto& d : datagrams) {
                if (o.truncate > 0 && unit(rng) < o.truncate) {
                    d.resize(d.size() / 2);
                    ++counters.truncated;
                }
                send_datagram(d);
            }
        });
    counters.frames = c.frames;
    counters.dropped = c.dropped;
    counters.reordered = c.reordered;
    return counters;
}

}  // namespace kinedex::sim
