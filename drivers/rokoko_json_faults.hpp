// Where a Rokoko Studio datagram's JSON is at fault, for what simdjson does not say: its
// first stage indexes the whole document before it is read and refuses bad UTF-8, a
// control character inside a string or a string never closed without an offset. Used on
// the fault path only (drivers/rokoko_decoder.cpp). Every reader here stops at a blank: the datagram's
// copy is followed by blanks (simdjson's padding).
#pragma once
#include <cstddef>

namespace kinedex::drivers {

struct RokokoJsonFault {
    std::size_t offset = 0;  // the first byte at fault
    bool truncated = false;  // the datagram ends inside what is at fault
};
// The first invalid UTF-8 sequence (utf8) or control character inside a string (else).
RokokoJsonFault locate_stage1_fault(const char* begin, std::size_t size, bool utf8);
// A string never closed: where it opened; truncated unless the datagram ends as a whole
// document does (with '}': a quote lost in the middle, which a parser reading in order
// finds at the first place the text stops being JSON, before that).
RokokoJsonFault locate_unclosed_string(const char* begin, std::size_t size);
// Whether the token at `at` is the datagram's last (only blanks after it): a datagram cut
// there ends early.
bool is_last_token(const char* begin, std::size_t size, const char* at);
// Whether the number token at `at` (JSON's grammar, RFC 8259) has no fraction and no exponent.
bool is_integer_token(const char* at);

}  // namespace kinedex::drivers
