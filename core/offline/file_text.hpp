// A whole file's text for a parser. Regular files only: a directory, a FIFO, a device is
// refused by name (and a FIFO never blocks the open). Large files are memory-mapped
// read-only (a string would be zero-filled and then copied into); smaller ones are read,
// into a buffer that is not zero-filled first (for many small clips on several threads,
// unmapping costs more than reading). The measurements: docs/design.md.
//
// A mapped file that another process truncates while it is parsed would fault (SIGBUS);
// here the faulting page is replaced by zeros instead, and parse() reports the file as
// changed while it was read.
#pragma once
#include <memory>
#include <string>
#include <string_view>

#include "kinedex/core/offline/error.hpp"

namespace kinedex {

class FileText {
public:
    static constexpr std::size_t kMapFrom = 16u << 20;  // bytes
    // Throws InputError naming the file when it is missing, not a regular file, or cannot
    // be read.
    explicit FileText(const std::string& path);
    ~FileText();
    FileText(const FileText&) = delete;
    FileText& operator=(const FileText&) = delete;
    std::string_view text() const { return {map_ ? static_cast<const char*>(map_) : copy_.get(), size_}; }

    // Runs parse() on the text; if the file shrank under the mapping meanwhile, throws
    // InputError saying so (whatever parse made of the zeros it read).
    template <class Parse>
    auto parse(Parse&& parse) const {
        try {
            auto result = parse();
            check_unchanged();
            return result;
        } catch (const InputError&) {
            check_unchanged();
            throw;
        }
    }

private:
    void check_unchanged() const;

    std::string path_;
    void* map_ = nullptr;
    std::size_t size_ = 0;
    int guard_slot_ = -1;  // the mapping's slot in the fault handler's table
    std::unique_ptr<char[]> copy_;
};

// Opens a regular file for reading (O_CLOEXEC); returns the descriptor and its size.
// Throws InputError: "no such file", "is a directory", "not a regular file", ...
int open_regular_file(const std::string& path, std::size_t& size);
// Reads `size` bytes of the open file into `out` and closes it; a file that ends sooner
// (it shrank since it was opened) is an InputError.
void read_whole_file(const std::string& path, int fd, char* out, std::size_t size);

}  // namespace kinedex
