#include "kinedex/core/offline/file_text.hpp"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <mutex>

namespace kinedex {

namespace {

// The mappings a truncation may fault in, for the SIGBUS handler: a fixed table, filled
// and emptied with atomics (the handler takes no lock and allocates nothing).
struct GuardedMapping {
    std::atomic<char*> begin{nullptr};
    std::atomic<std::size_t> size{0};
    std::atomic<bool> faulted{false};
};
constexpr int kGuardSlots = 64;
GuardedMapping g_mappings[kGuardSlots];
struct sigaction g_previous_bus {};

// A fault inside a guarded mapping: the page is replaced by a zero page (so the parser
// reads NULs, which end its numbers and lines) and the mapping marked. Any other SIGBUS is
// a real one: the previous handler's, or the default (the process ends).
extern "C" void on_bus_error(int sig, siginfo_t* info, void* context) {
    char* at = static_cast<char*>(info->si_addr);
    for (GuardedMapping& m : g_mappings) {
        char* begin = m.begin.load(std::memory_order_acquire);
        if (!begin || at < begin || at >= begin + m.size.load(std::memory_order_acquire)) continue;
        const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
        void* base = reinterpret_cast<void*>(reinterpret_cast<std::uintptr_t>(at) & ~(page - 1));
        if (::mmap(base, page, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0) == MAP_FAILED) break;
        m.faulted.store(true, std::memory_order_release);
        return;
    }
    if (g_previous_bus.sa_flags & SA_SIGINFO && g_previous_bus.sa_sigaction) {
        g_previous_bus.sa_sigaction(sig, info, context);
        return;
    }
    ::signal(SIGBUS, SIG_DFL);
    ::raise(SIGBUS);
}

void install_bus_handler() {
    static std::once_flag once;
    std::call_once(once, [] {
        struct sigaction sa {};
        sa.sa_sigaction = on_bus_error;
        sa.sa_flags = SA_SIGINFO | SA_NODEFER;
        sigemptyset(&sa.sa_mask);
        ::sigaction(SIGBUS, &sa, &g_previous_bus);
    });
}

int guard_mapping(void* begin, std::size_t size) {
    install_bus_handler();
    for (int i = 0; i < kGuardSlots; ++i) {
        char* expected = nullptr;
        GuardedMapping& m = g_mappings[i];
        m.size.store(size, std::memory_order_relaxed);
        m.faulted.store(false, std::memory_order_relaxed);
        if (m.begin.compare_exchange_strong(expected, static_cast<char*>(begin), std::memory_order_acq_rel)) return i;
    }
    return -1;  // every slot taken: the mapping is not guarded (read instead)
}

}  // namespace

int open_regular_file(const std::string& path, std::size_t& size) {
    // O_NONBLOCK: opening a FIFO does not wait for a writer (it is refused below).
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) {
        const int e = errno;
        fail_in_file(path, e == ENOENT    ? "no such file"
                           : e == EACCES  ? "permission denied"
                           : e == ENOTDIR ? "no such file (a part of the path is not a folder)"
                                          : std::string("cannot open file (") + std::strerror(e) + ")");
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        ::close(fd);
        fail_in_file(path, "cannot read file");
    }
    if (!S_ISREG(st.st_mode)) {
        ::close(fd);
        fail_in_file(
            path, S_ISDIR(st.st_mode) ? "is a directory, not a file" : "not a regular file (a FIFO, device or socket)");
    }
    size = static_cast<std::size_t>(st.st_size);
    return fd;
}

void read_whole_file(const std::string& path, int fd, char* out, std::size_t size) {
    std::size_t got = 0;
    while (got < size) {
        const ssize_t n = ::read(fd, out + got, size - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        got += static_cast<std::size_t>(n);
    }
    ::close(fd);
    if (got != size) fail_in_file(path, "cannot read file (it shrank while being read)");
}

FileText::FileText(const std::string& path) : path_(path) {
    const int fd = open_regular_file(path, size_);
    if (size_ >= kMapFrom) {
        // MAP_POPULATE: page tables filled in one call, not a fault a page.
        void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (m != MAP_FAILED) {
            guard_slot_ = guard_mapping(m, size_);
            if (guard_slot_ >= 0) {
                map_ = m;
                ::close(fd);
                return;
            }
            ::munmap(m, size_);
        }
    }
    copy_ = std::make_unique_for_overwrite<char[]>(size_);
    read_whole_file(path, fd, copy_.get(), size_);
}

void FileText::check_unchanged() const {
    if (guard_slot_ >= 0 && g_mappings[guard_slot_].faulted.load(std::memory_order_acquire))
        fail_in_file(path_, "the file changed (was truncated) while it was being read");
}

FileText::~FileText() {
    if (!map_) return;
    ::munmap(map_, size_);
    g_mappings[guard_slot_].begin.store(nullptr, std::memory_order_release);
}

}  // namespace kinedex
