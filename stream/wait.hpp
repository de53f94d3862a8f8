// How the pipeline's threads wait for a queue, without a lock or a system call per poll.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

namespace kinedex::stream {

// Called with the number of empty polls so far. Polling spins (a frame is usually a
// fraction of a microsecond away; a yield is a system call after which the scheduler may
// give the core away for tens of microseconds), yielding only once in a while so that a
// machine with more busy threads than cores still makes progress. Napping instead frees
// the core at the cost of a timer wake-up per frame. Measurements: docs/design.md.
inline void idle(bool poll, int& polls) {
    if (!poll) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        return;
    }
    if (++polls % 512 == 0) {
        std::this_thread::yield();
        return;
    }
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

// A count that one thread bumps and another sleeps on (a futex: C++20's atomic wait). The
// ringing side never blocks, and costs a system call only when the other side sleeps
// (libstdc++ counts waiters). The sleeper reads seen() before looking for work, then
// waits on that value: a ring in between makes the wait return at once.
class Doorbell {
public:
    void ring() {
        posted_.fetch_add(1, std::memory_order_release);
        posted_.notify_one();
    }
    std::uint32_t seen() const { return posted_.load(std::memory_order_acquire); }
    void wait(std::uint32_t seen) const { posted_.wait(seen, std::memory_order_acquire); }

private:
    std::atomic<std::uint32_t> posted_{0};
};

}  // namespace kinedex::stream
