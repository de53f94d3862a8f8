// The doorbell's sleep and ring between two threads: a sleeper never misses a ring (it
// would sleep for good), whichever of the two rings the producer uses.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#include "kinedex/stream/wait.hpp"

namespace {

using namespace std::chrono_literals;
using kinedex::stream::Doorbell;

struct HandOffs {
    int slept = 0;         // times the consumer went to sleep
    bool stalled = false;  // the consumer slept through the producer's last ring
};

// The producer publishes 1..count, ringing after each, and pauses every few so that the
// consumer runs dry and sleeps. A watchdog rings once the consumer has made no progress
// for two seconds after the producer's end, and says so: a lost wake-up.
template <class Ring>
HandOffs hand_off(int count, Ring ring, bool look_again) {
    Doorbell bell;
    std::atomic<int> produced{0}, consumed{0};
    std::atomic<bool> stalled{false};
    HandOffs result;
    std::jthread consumer([&] {
        int seen_value = 0;
        while (seen_value < count) {
            const std::uint32_t seen = bell.seen();
            if (const int now = produced.load(std::memory_order_acquire); now > seen_value) {
                seen_value = now;
                consumed.store(now, std::memory_order_release);
                continue;
            }
            ++result.slept;
            if (look_again)
                bell.sleep(seen, [&] { return produced.load(std::memory_order_acquire) == seen_value; });
            else
                bell.wait(seen);
        }
    });
    std::jthread producer([&] {
        for (int i = 1; i <= count; ++i) {
            produced.store(i, std::memory_order_release);
            ring(bell);
            if (i % 16 == 0) std::this_thread::sleep_for(20us);
        }
    });
    producer.join();
    auto last_progress = std::chrono::steady_clock::now();
    int last = consumed.load();
    while (consumed.load() < count) {
        std::this_thread::sleep_for(10ms);
        if (const int now = consumed.load(); now != last) last = now, last_progress = std::chrono::steady_clock::now();
        if (std::chrono::steady_clock::now() - last_progress > 2s) {
            stalled = true;
            bell.ring();  // frees the sleeper, so that the test ends and says why
            last_progress = std::chrono::steady_clock::now();
        }
    }
    consumer.join();
    result.stalled = stalled.load();
    return result;
}

TEST(Doorbell, ASleeperIsWokenByEveryRingIfAsleep) {
    const HandOffs h = hand_off(
        20000, [](Doorbell& b) { b.ring_if_asleep(); }, true);
    EXPECT_FALSE(h.stalled) << "the consumer slept through a ring_if_asleep";
    EXPECT_GT(h.slept, 100) << "the consumer hardly slept: the sleeping path was not tried";
}

TEST(Doorbell, AWaiterIsWokenByEveryRing) {
    const HandOffs h = hand_off(
        20000, [](Doorbell& b) { b.ring(); }, false);
    EXPECT_FALSE(h.stalled) << "the consumer slept through a ring";
    EXPECT_GT(h.slept, 100) << "the consumer hardly slept: the sleeping path was not tried";
}

// A ring between seen() and the sleep (nobody asleep yet, so no wake-up call) still ends
// the sleep: the count has moved on. A sleeper that missed it would sleep until the
// watchdog's ring, and the test says so.
TEST(Doorbell, ARingBeforeTheSleepEndsItAtOnce) {
    Doorbell bell;
    const std::uint32_t seen = bell.seen();
    bell.ring();
    std::atomic<bool> returned{false};
    std::jthread sleeper([&] {
        bell.wait(seen);
        returned.store(true);
    });
    for (int i = 0; i < 200 && !returned.load(); ++i) std::this_thread::sleep_for(10ms);
    const bool at_once = returned.load();
    if (!at_once) bell.ring();  // frees the sleeper, so that the test ends and says why
    sleeper.join();
    EXPECT_TRUE(at_once) << "the sleep missed a ring that came before it";
}

}  // namespace
