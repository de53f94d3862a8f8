// Large buffers written once from start to end (a parsed motion's channels, its joint
// positions) are backed by huge pages where the kernel offers them on request
// (Linux transparent huge pages in "madvise" mode): one page fault per 2 MB instead of one
// per 4 KB when the buffer is first written (what the faults cost: docs/design.md).
// Private to core/offline.
#pragma once
#include <cstddef>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace kinedex {

// A hint: the part of [data, data + bytes) that covers whole huge pages; nothing when the
// platform has no such pages or declines.
inline void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
    const auto at = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t begin = (at + kHuge - 1) & ~(kHuge - 1), end = (at + bytes) & ~(kHuge - 1);
    if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
    (void)data, (void)bytes;
#endif
}

}  // namespace kinedex
