#include "kinedex/stream/osc_sink.hpp"

#include <lo/lo.h>
#include <netdb.h>
#include <sys/socket.h>
#include <sys/types.h>

#include <charconv>
#include <stdexcept>

namespace kinedex::stream {

struct OscSink::Address {
    lo_address address;
    explicit Address(lo_address a) : address(a) {}
    Address(const Address&) = delete;
    Address& operator=(const Address&) = delete;
    ~Address() { lo_address_free(address); }
};

OscSink::OscSink(const std::string& host_port, OscRoute default_route, std::map<std::string, OscRoute> per_pattern)
    : default_(std::move(default_route)), routes_(std::move(per_pattern)) {
    const auto colon = host_port.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size())
        throw std::invalid_argument("OSC target must be HOST:PORT, got '" + host_port + "'");
    const std::string host = host_port.substr(0, colon), port = host_port.substr(colon + 1);
    int port_number = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), port_number);
    if (ec != std::errc() || end != port.data() + port.size() || port_number < 1 || port_number > 65535)
        throw std::invalid_argument("OSC target '" + host_port + "': the port must be a number from 1 to 65535");
    // Resolved now, so that a target that cannot be reached is an error at the start, not
    // a silent failure at every trigger.
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (const int e = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &found); e != 0)
        throw std::invalid_argument("OSC target '" + host_port + "': cannot resolve host '" + host + "' (" +
                                    ::gai_strerror(e) + ")");
    ::freeaddrinfo(found);
    lo_address address = lo_address_new(host.c_str(), port.c_str());
    if (!address) throw std::invalid_argument("cannot use OSC target '" + host_port + "'");
    address_ = std::make_unique<Address>(address);
}

OscSink::~OscSink() = default;

void OscSink::trigger(const Trigger& t, const Pattern& p, double) {
    auto it = routes_.find(p.name);
    const OscRoute& route = it != routes_.end() ? it->second : default_;
    std::string path = route.address;
    for (auto at = path.find("{name}"); at != std::string::npos; at = path.find("{name}")) path.replace(at, 6, p.name);
    lo_message m = lo_message_new();
    if (route.int_args.empty()) {
        lo_message_add_string(m, p.name.c_str());
        lo_message_add_int32(m, static_cast<int32_t>(t.frame));
        lo_message_add_float(m, static_cast<float>(t.t));
    } else {
        for (int a : route.int_args) lo_message_add_int32(m, a);
    }
    const int r = lo_send_message(address_->address, path.c_str(), m);
    lo_message_free(m);
    (r >= 0 ? sent_ : failed_)++;
}

}  // namespace kinedex::stream
