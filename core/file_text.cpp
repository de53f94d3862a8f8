#include "core/file_text.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.hpp"
#include "core/text.hpp"

namespace kinedex {

FileText::FileText(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) fail_in_file(path, "cannot open file");
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && static_cast<std::size_t>(st.st_size) >= kMapFrom) {
        // MAP_POPULATE: page tables filled in one call, not a fault a page. A file truncated
        // by another process while mapped would fault (SIGBUS); recordings are read once
        // written.
        void* m = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (m != MAP_FAILED) {
            map_ = m;
            size_ = static_cast<std::size_t>(st.st_size);
        }
    }
    ::close(fd);
    if (!map_) copy_ = read_file(path);
}

FileText::~FileText() {
    if (map_) ::munmap(map_, size_);
}

}  // namespace kinedex
