#include "core/offline/error.hpp"

namespace kinedex {

void fail_at_line(const std::string& file, std::size_t line, const std::string& msg) {
    throw InputError(file + ":" + std::to_string(line) + ": " + msg);
}

void fail_at_byte(const std::string& file, std::uint64_t offset, const std::string& msg) {
    throw InputError(file + ": byte " + std::to_string(offset) + ": " + msg);
}

void fail_in_file(const std::string& file, const std::string& msg) {
    throw InputError(file + ": " + msg);
}

}  // namespace kinedex
