// A whole file's text for a parser. Large files are memory-mapped read-only (a string
// would be zero-filled and then copied into); smaller ones are read, into a buffer that is
// not zero-filled first (for many small clips on several threads, unmapping costs more
// than reading). The measurements: docs/design.md.
#pragma once
#include <memory>
#include <string>
#include <string_view>

namespace kinedex {

class FileText {
public:
    static constexpr std::size_t kMapFrom = 16u << 20;  // bytes
    // Throws InputError naming the file when it cannot be opened or read.
    explicit FileText(const std::string& path);
    ~FileText();
    FileText(const FileText&) = delete;
    FileText& operator=(const FileText&) = delete;
    std::string_view text() const { return {map_ ? static_cast<const char*>(map_) : copy_.get(), size_}; }

private:
    void* map_ = nullptr;
    std::size_t size_ = 0;
    std::unique_ptr<char[]> copy_;
};

}  // namespace kinedex
