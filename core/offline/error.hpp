// Errors in what the user named (a file, an option, an argument): kinedex's one error type
// (core/runtime/error.hpp), of input whose message names the file and the place in it, so
// that the command line prints it as one clear line and exits 1.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include "kinedex/core/runtime/error.hpp"

namespace kinedex {

class InputError : public Error {
public:
    using Error::Error;
};

// The text with any byte that is not part of valid UTF-8, and any control character but a
// tab, written as \xNN: an error message may quote a file's bytes, and a terminal or a
// JSON consumer must get text.
std::string printable(std::string_view s);

// Every message below passes through printable.
// "FILE:LINE: message"
[[noreturn]] void fail_at_line(const std::string& file, std::size_t line, const std::string& msg);
// "FILE: byte OFFSET: message"
[[noreturn]] void fail_at_byte(const std::string& file, std::uint64_t offset, const std::string& msg);
// "FILE: message"
[[noreturn]] void fail_in_file(const std::string& file, const std::string& msg);

}  // namespace kinedex
