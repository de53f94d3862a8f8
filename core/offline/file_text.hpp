// A whole file's text for a parser. Large files are memory-mapped read-only: reading a
// 90 MB BVH into a string zero-filled and then copied it, 45 % of a full-speed replay.
// Smaller ones are read, into a buffer that is not zero-filled first: for many small clips
// on several threads mapping measured slower (0.40-0.47 against 0.53-0.69 M frames/s
// indexing HDM05), unmapping being the cost.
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
