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

// How long a sleeping thread (PipelineOptions::poll false) spins on an empty ring before it
// goes to sleep. At full speed the next frame comes sooner, so the thread never sleeps and
// the producer never pays for a wake-up; at a device's rate (milliseconds between frames)
// it sleeps after a small part of each frame's time.
inline constexpr std::int64_t kSpinBeforeSleepNs = 50'000;

// A thread's spinning since its ring went empty; reset() when it finds work.
class SpinThenSleep {
public:
    void reset() { polls_ = 0; }
    // Spins once; false once the ring has been empty for kSpinBeforeSleepNs: time to sleep.
    bool spin() {
        if (polls_++ % 256 == 0) {
            const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                         std::chrono::steady_clock::now().time_since_epoch())
                                         .count();
            if (polls_ == 1) since_ = now;
            if (now - since_ >= kSpinBeforeSleepNs) return false;
        }
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
        return true;
    }

private:
    int polls_ = 0;
    std::int64_t since_ = 0;
};

// Sleeping on a 32-bit word until it is no longer `expected` (or a spurious wake-up), and
// waking one sleeper. On Linux a private futex: std::atomic's wait first spins with
// sched_yield, and its shared futex makes every wake-up look up the page (get_futex_key),
// which a virtual machine makes dear for the producer that rings (docs/design.md, "Waking
// without a shared futex").
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected);
void futex_wake_one(std::atomic<std::uint32_t>& word);

// A count that one thread bumps and another sleeps on. The ringing side never blocks, and
// makes a system call only when the other thread sleeps or is about to. The sleeper reads
// seen() before looking for work, then sleeps on that value: a ring in between makes the
// sleep return at once.
// For a producer that would ring on every frame, ring_if_asleep() checks for a sleeper
// without a read-modify-write: a ring is one on a cache line the sleeper reads on every
// look. The sleeper's announcement and the ringer's check are ordered by fences, as in an
// eventcount: either the sleeper sees the new work, or the ringer sees the sleeper and
// wakes it. The ringer's fence is not free at full speed (docs/design.md, "Waiting"), so a
// consumer that polls takes no ring at all.
#if defined(__SANITIZE_THREAD__)
#define KINEDEX_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define KINEDEX_TSAN 1
#endif
#endif

class Doorbell {
public:
    // Either ring: after the work is visible (pushed).
    void ring() {
        posted_.fetch_add(1, std::memory_order_seq_cst);
        if (asleep_.load(std::memory_order_seq_cst)) futex_wake_one(posted_);
    }
    void ring_if_asleep() {
#ifdef KINEDEX_TSAN
        // ThreadSanitizer has no fences: a seq_cst read-modify-write orders the same.
        if (asleep_.fetch_or(0, std::memory_order_seq_cst)) ring();
#else
        std::atomic_thread_fence(std::memory_order_seq_cst);
        if (asleep_.load(std::memory_order_relaxed)) ring();
#endif
    }
    std::uint32_t seen() const {
        return posted_.load(std::memory_order_acquire);
    }
    // Sleeps until a ring after seen() (at once if there was one).
    void wait(std::uint32_t seen) {
        sleep(seen, [] { return true; });
    }
    // Announces the sleep, looks again (no_work()), and sleeps unless there is work now or
    // a ring came after seen().
    template <class NoWork>
    void sleep(std::uint32_t seen, NoWork&& no_work) {
#ifdef KINEDEX_TSAN
        asleep_.exchange(1, std::memory_order_seq_cst);
#else
        asleep_.store(1, std::memory_order_relaxed);
        std::atomic_thread_fence(std::memory_order_seq_cst);
#endif
        if (no_work()) futex_wait(posted_, seen);
        asleep_.store(0, std::memory_order_relaxed);
    }

private:
    std::atomic<std::uint32_t> posted_{0};
    std::atomic<std::uint32_t> asleep_{0};  // 1 while the sleeper sleeps or is about to
};

}  // namespace kinedex::stream
