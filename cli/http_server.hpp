// An HTTP server (cpp-httplib's) that keeps the rules of cli/http_guard.hpp at the
// connection: it owns each connection's loop, so that
// - a connection has kRequestReadTime to send a request (head and body), and at most
//   kMaxHeadBytes + kMaxBodyBytes of it, however slowly it drips (slowloris);
// - at most kMaxConnections are open (kMaxConnectionsPerClient from one address); a new
//   one past a limit pushes out the oldest that is still sending its request or idle
//   between requests, and is refused (503, JSON) only when every open one is being
//   answered; one address has at most kMaxUnansweredPerClient still sending;
// - a request's head is checked (HttpGuard::refuse_head) before its body is read, and a
//   refused request closes its connection;
// - it binds without SO_REUSEPORT: a second server on a port in use fails to start.
// Include it last: <httplib.h> brings <resolv.h>, whose _res macro breaks Eigen's headers.
#pragma once
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <mutex>
#include <string>

#include "cli/http_guard.hpp"

namespace kinedex::cli {

struct ConnectionCounts {
    std::size_t open = 0, answering = 0, refused = 0, pushed_out = 0;
};

class GuardedServer final : public httplib::Server {
public:
    GuardedServer();
    // The rules of requests (set before listening: the hosts are known once bound).
    void set_guard(const HttpGuard* guard) { guard_ = guard; }
    // Binds HOST:PORT (0: any free port) and returns the port; InputError "address in
    // use" when another server holds it.
    int bind_exclusive(const std::string& host, int port);
    ConnectionCounts counts() const;

    // For the handlers, on the thread answering: this connection's request has been read
    // (no read deadline from here on, and it is no longer pushed out).
    static void answering();
    // The request as the rules see it.
    static HttpRequest request_of(const httplib::Request& req);
    static void send(const HttpReply& reply, httplib::Response& res);

private:
    struct Connection {
        std::uint64_t id;
        std::string client;
        int handle;  // a duplicate of the socket: shutting it down ends the connection's reads
        std::chrono::steady_clock::time_point since;
        bool answering = false, pushed_out = false;
    };
    bool process_and_close_socket(socket_t sock) override;
    std::uint64_t admit(const std::string& client, int sock);
    void release(std::uint64_t id);
    void push_out(Connection& c);  // under mutex_

    const HttpGuard* guard_ = nullptr;
    mutable std::mutex mutex_;
    std::list<Connection> open_;
    std::uint64_t next_id_ = 1;
    std::size_t refused_ = 0, pushed_out_ = 0;
};

}  // namespace kinedex::cli
