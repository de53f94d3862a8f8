#include "core/offline/file_text.hpp"

#include <errno.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>

#include "core/offline/error.hpp"
#include "core/offline/text.hpp"

namespace kinedex {

FileText::FileText(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) fail_in_file(path, "cannot open file");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        const std::string text = read_file(path);  // not a regular file: read as a stream
        copy_ = std::make_unique_for_overwrite<char[]>(text.size());
        std::copy(text.begin(), text.end(), copy_.get());
        size_ = text.size();
        return;
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ >= kMapFrom) {
        // MAP_POPULATE: page tables filled in one call, not a fault a page. A file truncated
        // by another process while mapped would fault (SIGBUS); recordings are read once
        // written.
        void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (m != MAP_FAILED) {
            map_ = m;
            ::close(fd);
            return;
        }
    }
    copy_ = std::make_unique_for_overwrite<char[]>(size_);
    std::size_t got = 0;
    while (got < size_) {
        const ssize_t n = ::read(fd, copy_.get() + got, size_ - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        got += static_cast<std::size_t>(n);
    }
    ::close(fd);
    if (got != size_) fail_in_file(path, "cannot read file");
}

FileText::~FileText() {
    if (map_) ::munmap(map_, size_);
}

}  // namespace kinedex
