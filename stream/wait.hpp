// How the pipeline's threads wait for a queue, without a lock or a system call per poll.
#pragma once
#include <chrono>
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

}  // namespace kinedex::stream
