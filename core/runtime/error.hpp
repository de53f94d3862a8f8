// kinedex's one error type. Every failure the libraries report, from a file, a pattern, an
// option, a device or an address, is an Error whose message names where: the file and
// line, the byte offset, the field or the address. It is thrown where something is set up
// (a file read, a source opened, a stage configured); what runs once per frame reports
// nothing, it counts (a malformed packet, a lost frame). InputError (core/offline/error.hpp)
// is the Error of input the user named, which the command prints as it is.
//
// It is a std::invalid_argument: what went wrong is what the caller gave (a Python caller
// sees a ValueError), and code that caught the standard type before this one went on
// catching it.
#pragma once
#include <stdexcept>

namespace kinedex {

class Error : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

}  // namespace kinedex
