#include "kinedex/stream/wait.hpp"

#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace kinedex::stream {

// A private futex is keyed by the address within the process: no page lookup per call.
#if defined(__linux__)
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
              std::atomic<std::uint32_t>::is_always_lock_free);

void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected) {
    // Returns at once if the word is no longer `expected`; EINTR and spurious wake-ups are
    // the caller's to look again after.
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, expected, nullptr, nullptr, 0);
}

void futex_wake_one(std::atomic<std::uint32_t>& word) {
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
}
#else
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected) {
    word.wait(expected, std::memory_order_acquire);
}

void futex_wake_one(std::atomic<std::uint32_t>& word) {
    word.notify_one();
}
#endif

}  // namespace kinedex::stream
