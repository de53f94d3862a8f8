#include "kinedex/drivers/osc_reader.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "kinedex/drivers/detail/big_endian.hpp"

namespace kinedex::drivers {
namespace {

constexpr int kMaxBundleDepth = 8;

using detail::be32;

// A NUL-terminated string padded to four bytes at data[at]; its length with padding, or 0
// when it runs past the end.
std::size_t padded_string(std::span<const std::uint8_t> data, std::size_t at, std::string_view& out) {
    const void* nul = at < data.size() ? std::memchr(data.data() + at, 0, data.size() - at) : nullptr;
    if (!nul) return 0;
    const std::size_t length = static_cast<const std::uint8_t*>(nul) - (data.data() + at);
    const std::size_t padded = (length + 4) & ~std::size_t{3};
    if (at + padded > data.size()) return 0;
    out = {reinterpret_cast<const char*>(data.data() + at), length};
    return padded;
}

// Bytes the argument of type tag t takes at args[at] (T, F, N and I take none), or -1
// when it is malformed.
std::int64_t argument_size(char t, std::span<const std::uint8_t> args, std::size_t at) {
    std::size_t n = 0;
    switch (t) {
        case 'i':
        case 'f':
        case 'c':
        case 'r':
        case 'm':
            n = 4;
            break;
        case 'h':
        case 'd':
        case 't':
            n = 8;
            break;
        case 'T':
        case 'F':
        case 'N':
        case 'I':
            return 0;
        case 's':
        case 'S': {
            std::string_view s;
            const std::size_t padded = padded_string(args, at, s);
            return padded == 0 ? -1 : static_cast<std::int64_t>(padded);
        }
        case 'b': {
            if (at + 4 > args.size()) return -1;
            const std::size_t size = be32(args.data() + at);
            n = 4 + ((size + 3) & ~std::size_t{3});
            break;
        }
        default:
            return -1;
    }
    return n <= args.size() - at ? static_cast<std::int64_t>(n) : -1;
}

// What a packet holds, in order, as the checking pass found it (so that delivering it does
// not parse it again).
struct Element {
    enum Kind : unsigned char { begin, end, message } kind;
    // Trivial members, so that the array of them is not initialized per packet.
    const char *address, *types;
    const std::uint8_t* args;
    std::uint32_t address_size, types_size, args_size;
};
constexpr std::size_t kMaxElements = 256;

class Reader {
public:
    explicit Reader(OscVisitor* v) : visitor_(v) {}
    const Fault& fault() const { return fault_; }
    // Elements found, when they all fit (else the packet is read again to deliver it).
    std::span<const Element> elements() const { return {elements_, overflow_ ? 0 : count_}; }
    bool complete() const { return !overflow_; }

    bool element(std::span<const std::uint8_t> data, std::size_t base, int depth) {
        if (data.size() >= 8 && std::memcmp(data.data(), "#bundle", 8) == 0) return bundle(data, base, depth);
        return message(data, base);
    }

private:
    bool fail(std::size_t at, const char* reason) {
        fault_ = {at, reason};
        return false;
    }
    void note(Element e) {
        if (count_ < kMaxElements)
            elements_[count_++] = e;
        else
            overflow_ = true;
    }

    bool bundle(std::span<const std::uint8_t> data, std::size_t base, int depth) {
        if (depth >= kMaxBundleDepth) return fail(base, "a bundle nested too deep");
        if (data.size() < 16) return fail(base + data.size(), "a bundle shorter than its header");
        if (visitor_) visitor_->bundle_begin();
        note({Element::begin, nullptr, nullptr, nullptr, 0, 0, 0});
        for (std::size_t at = 16; at < data.size();) {
            if (at + 4 > data.size()) return fail(base + at, "a bundle element's size truncated");
            const std::size_t size = be32(data.data() + at);
            if (size == 0 || size % 4 != 0 || size > data.size() - at - 4)
                return fail(base + at, "a bundle element's size wrong");
            if (!element(data.subspan(at + 4, size), base + at + 4, depth + 1)) return false;
            at += 4 + size;
        }
        if (visitor_) visitor_->bundle_end();
        note({Element::end, nullptr, nullptr, nullptr, 0, 0, 0});
        return true;
    }

    bool message(std::span<const std::uint8_t> data, std::size_t base) {
        std::string_view address, types;
        const std::size_t a = padded_string(data, 0, address);
        if (a == 0 || address.empty() || address[0] != '/') return fail(base, "no address");
        const std::size_t t = padded_string(data, a, types);
        if (t == 0 || types.empty() || types[0] != ',') return fail(base + a, "no type tags");
        types.remove_prefix(1);
        const std::span<const std::uint8_t> args = data.subspan(a + t);
        std::size_t at = 0;
        for (char c : types) {
            const std::int64_t n = argument_size(c, args, at);
            if (n < 0) return fail(base + a + t + at, "an argument malformed");
            at += static_cast<std::size_t>(n);
        }
        if (at != args.size()) return fail(base + a + t + at, "bytes past the arguments");
        if (visitor_) {
            OscMessage m(address, types, args);
            visitor_->message(m);
        }
        note({Element::message, address.data(), types.data(), args.data(), static_cast<std::uint32_t>(address.size()),
              static_cast<std::uint32_t>(types.size()), static_cast<std::uint32_t>(args.size())});
        return true;
    }

    OscVisitor* visitor_;
    Fault fault_;
    Element elements_[kMaxElements];
    std::size_t count_ = 0;
    bool overflow_ = false;
};

}  // namespace

bool OscMessage::next_string(std::string_view& out) {
    if (next_type_ >= types_.size() || types_[next_type_] != 's') return false;
    const std::size_t n = padded_string(args_, offset_, out);
    if (n == 0) return false;
    offset_ += n;
    ++next_type_;
    return true;
}

bool OscMessage::next_float(float& out) {
    if (next_type_ >= types_.size() || types_[next_type_] != 'f' || offset_ + 4 > args_.size()) return false;
    out = std::bit_cast<float>(be32(args_.data() + offset_));
    offset_ += 4;
    ++next_type_;
    return true;
}

bool OscMessage::next_int(std::int32_t& out) {
    if (next_type_ >= types_.size() || types_[next_type_] != 'i' || offset_ + 4 > args_.size()) return false;
    out = static_cast<std::int32_t>(be32(args_.data() + offset_));
    offset_ += 4;
    ++next_type_;
    return true;
}

bool OscMessage::number_next() const {
    if (next_type_ >= types_.size()) return false;
    const char t = types_[next_type_];
    return t == 'f' || t == 'i' || t == 'd' || t == 'h';
}

bool OscMessage::next_number(float& out) {
    if (next_type_ < types_.size() && types_[next_type_] == 'f') return next_float(out);
    if (!number_next()) return false;
    const char t = types_[next_type_];
    const std::size_t n = t == 'f' || t == 'i' ? 4 : 8;
    if (offset_ + n > args_.size()) return false;
    const std::uint8_t* p = args_.data() + offset_;
    if (t == 'f') {
        out = std::bit_cast<float>(be32(p));
    } else if (t == 'i') {
        out = static_cast<float>(static_cast<std::int32_t>(be32(p)));
    } else {
        const std::uint64_t bits = (std::uint64_t{be32(p)} << 32) | be32(p + 4);
        const double d = t == 'd' ? std::bit_cast<double>(bits) : static_cast<double>(static_cast<std::int64_t>(bits));
        // Past a float's range (undefined as a conversion): infinite, which no reader accepts.
        out = std::isnan(d) || std::fabs(d) <= std::numeric_limits<float>::max()
                  ? static_cast<float>(d)
                  : std::copysign(std::numeric_limits<float>::infinity(), static_cast<float>(d > 0 ? 1 : -1));
    }
    offset_ += n;
    ++next_type_;
    return true;
}

Fault read_osc_packet(std::span<const std::uint8_t> packet, OscVisitor& visitor) {
    if (packet.empty() || packet.size() % 4 != 0) return {packet.size(), "a size not a multiple of 4"};
    // Checked whole first, so that a malformed packet delivers nothing.
    Reader check(nullptr);
    if (!check.element(packet, 0, 0)) return check.fault();
    if (!check.complete()) {
        Reader deliver(&visitor);
        deliver.element(packet, 0, 0);
        return deliver.fault();
    }
    for (const Element& e : check.elements()) {
        if (e.kind == Element::begin) {
            visitor.bundle_begin();
        } else if (e.kind == Element::end) {
            visitor.bundle_end();
        } else {
            OscMessage m({e.address, e.address_size}, {e.types, e.types_size}, {e.args, e.args_size});
            visitor.message(m);
        }
    }
    return {};
}

}  // namespace kinedex::drivers
