#include "cli/http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "kinedex/core/offline/error.hpp"

namespace kinedex::cli {

namespace {

using Clock = std::chrono::steady_clock;

int millis_until(Clock::time_point t) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(t - Clock::now()).count();
    return static_cast<int>(std::clamp<long long>(ms, 0, 60'000));
}

// One connection's socket as httplib reads and writes it. While armed (a request being
// read) a read waits at most until the deadline and the request's bytes are counted.
class GuardedStream final : public httplib::Stream {
public:
    GuardedStream(int sock, std::chrono::milliseconds read_timeout, std::chrono::milliseconds write_timeout)
        : sock_(sock), read_timeout_(read_timeout), write_timeout_(write_timeout) {}
    void arm() {
        deadline_ = Clock::now() + kRequestReadTime;
        bytes_left_ = kMaxHeadBytes + kMaxBodyBytes;
        armed_ = true;
    }
    void disarm() { armed_ = false; }

    bool is_readable() const override { return wait(POLLIN, read_wait()) > 0; }
    bool is_writable() const override { return wait(POLLOUT, static_cast<int>(write_timeout_.count())) > 0; }
    ssize_t read(char* ptr, size_t size) override {
        if (armed_ && bytes_left_ == 0) return -1;  // past kMaxHeadBytes + kMaxBodyBytes
        if (wait(POLLIN, read_wait()) <= 0) return -1;
        if (armed_) size = std::min(size, bytes_left_);
        ssize_t n;
        do n = ::recv(sock_, ptr, size, 0);
        while (n < 0 && errno == EINTR);
        if (n > 0 && armed_) bytes_left_ -= static_cast<std::size_t>(n);
        return n;
    }
    ssize_t write(const char* ptr, size_t size) override {
        if (!is_writable()) return -1;
        ssize_t n;
        do n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
        while (n < 0 && errno == EINTR);
        return n;
    }
    void get_remote_ip_and_port(std::string& ip, int& port) const override { address_of(true, ip, port); }
    void get_local_ip_and_port(std::string& ip, int& port) const override { address_of(false, ip, port); }
    socket_t socket() const override { return sock_; }

private:
    int read_wait() const {
        const int plain = static_cast<int>(read_timeout_.count());
        return armed_ ? std::min(plain, millis_until(deadline_)) : plain;
    }
    int wait(short events, int ms) const {
        pollfd p{sock_, events, 0};
        int r;
        do r = ::poll(&p, 1, ms);
        while (r < 0 && errno == EINTR);
        if (r > 0 && (p.revents & (POLLERR | POLLNVAL))) return -1;
        return r;
    }
    void address_of(bool peer, std::string& ip, int& port) const {
        sockaddr_storage a{};
        socklen_t len = sizeof a;
        const int r = peer ? ::getpeername(sock_, reinterpret_cast<sockaddr*>(&a), &len)
                           : ::getsockname(sock_, reinterpret_cast<sockaddr*>(&a), &len);
        ip.clear(), port = 0;
        if (r != 0) return;
        char text[INET6_ADDRSTRLEN] = {};
        if (a.ss_family == AF_INET) {
            const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
            ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof text);
            port = ntohs(v4->sin_port);
        } else if (a.ss_family == AF_INET6) {
            const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
            ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof text);
            port = ntohs(v6->sin6_port);
        }
        ip = text;
    }
    int sock_;
    std::chrono::milliseconds read_timeout_, write_timeout_;
    Clock::time_point deadline_{};
    std::size_t bytes_left_ = 0;
    bool armed_ = false;
};

// The connection the calling thread is answering, if any.
struct ThisConnection {
    GuardedServer* server = nullptr;
    GuardedStream* stream = nullptr;
    std::uint64_t id = 0;
    bool close_after = false;  // a refused request: its body (unread) must not be taken for the next
};
thread_local ThisConnection this_connection;

constexpr std::size_t kRequestsPerConnection = 100;
constexpr auto kReadTimeout = std::chrono::seconds(2);   // one read's wait, once a request has been read
constexpr auto kWriteTimeout = std::chrono::seconds(5);  // one write's wait: a page that reads nothing is let go

void write_refusal(int sock, int status, const std::string& message) {
    const std::string body = json_text({{"error", message}});
    const std::string text = "HTTP/1.1 " + std::to_string(status) +
                             (status == 503 ? " Service Unavailable" : " Error") +
                             "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
                             "\r\nConnection: close\r\n\r\n" + body;
    [[maybe_unused]] const ssize_t n = ::send(sock, text.data(), text.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

std::string peer_of(int sock) {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getpeername(sock, reinterpret_cast<sockaddr*>(&a), &len) != 0) return "?";
    char text[INET6_ADDRSTRLEN] = {};
    if (a.ss_family == AF_INET)
        ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(&a)->sin_addr, text, sizeof text);
    else if (a.ss_family == AF_INET6)
        ::inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6*>(&a)->sin6_addr, text, sizeof text);
    return text;
}

}  // namespace

GuardedServer::GuardedServer() {
    new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };
    // SO_REUSEADDR only (a port left in TIME_WAIT can be bound again), not httplib's
    // SO_REUSEPORT, under which a second server shares the port with the first.
    set_socket_options([](socket_t sock) {
        int yes = 1;
        ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    set_payload_max_length(kMaxBodyBytes);
    // What the answers' Keep-Alive header says; process_and_close_socket keeps to it.
    set_keep_alive_max_count(kRequestsPerConnection);
    set_keep_alive_timeout(std::chrono::duration_cast<std::chrono::seconds>(kKeepAliveIdle).count());
    set_read_timeout(kReadTimeout);
    set_write_timeout(kWriteTimeout);
    set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        if (!guard_) return HandlerResponse::Unhandled;
        const HttpRequest r = request_of(req);
        if (const auto refusal = guard_->refuse_head(r, access_of(r))) {
            send(error_reply(refusal->status, refusal->message), res);
            this_connection.close_after = true;
            return HandlerResponse::Handled;
        }
        return HandlerResponse::Unhandled;
    });
    // httplib's own refusals (a request it cannot parse, a body past the limit) in JSON.
    set_error_handler(HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return HandlerResponse::Unhandled;
        send(error_reply(res.status, "HTTP " + std::to_string(res.status) + ": the request was refused"), res);
        this_connection.close_after = true;
        return HandlerResponse::Handled;
    }));
    set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr e) {
        std::string what = "internal error";
        try {
            std::rethrow_exception(e);
        } catch (const std::exception& x) {
            what = x.what();
        } catch (...) {
        }
        send(error_reply(500, what), res);
    });
}

int GuardedServer::bind_exclusive(const std::string& host, int port) {
    errno = 0;
    const int bound = port == 0 ? bind_to_any_port(host) : (bind_to_port(host, port) ? port : -1);
    if (bound < 0) {
        const int e = errno;
        throw InputError("cannot listen on " + host + ":" + std::to_string(port) + ": " +
                         (e == EADDRINUSE ? std::string("address in use (another server on that port?)")
                          : e             ? std::string(std::strerror(e))
                                          : std::string("no such address")));
    }
    return bound;
}

ConnectionCounts GuardedServer::counts() const {
    const std::lock_guard lock(mutex_);
    ConnectionCounts c;
    for (const Connection& x : open_)
        if (!x.pushed_out) ++c.open, c.answering += x.answering;
    c.refused = refused_, c.pushed_out = pushed_out_;
    return c;
}

void GuardedServer::push_out(Connection& c) {
    c.pushed_out = true;
    ++pushed_out_;
    ::shutdown(c.handle, SHUT_RDWR);  // its read returns at once; its thread closes it
}

std::uint64_t GuardedServer::admit(const std::string& client, int sock) {
    const std::lock_guard lock(mutex_);
    auto oldest_waiting = [&](bool same_client) {
        Connection* best = nullptr;
        for (Connection& c : open_)
            if (!c.pushed_out && !c.answering && (!same_client || c.client == client) &&
                (!best || c.since < best->since))
                best = &c;
        return best;
    };
    std::size_t all = 0, mine = 0, mine_waiting = 0;
    for (const Connection& c : open_)
        if (!c.pushed_out) ++all, mine += c.client == client, mine_waiting += c.client == client && !c.answering;
    if (mine_waiting >= kMaxUnansweredPerClient) push_out(*oldest_waiting(true)), --all, --mine;
    if (mine >= kMaxConnectionsPerClient) {
        Connection* c = oldest_waiting(true);
        if (!c) return ++refused_, 0;
        push_out(*c), --all, --mine;
    }
    if (all >= kMaxConnections) {
        Connection* c = oldest_waiting(false);
        if (!c) return ++refused_, 0;
        push_out(*c);
    }
    const int handle = ::dup(sock);
    if (handle < 0) return ++refused_, 0;
    open_.push_back({next_id_, client, handle, Clock::now()});
    return next_id_++;
}

void GuardedServer::release(std::uint64_t id) {
    const std::lock_guard lock(mutex_);
    for (auto it = open_.begin(); it != open_.end(); ++it)
        if (it->id == id) {
            ::close(it->handle);
            open_.erase(it);
            return;
        }
}

void GuardedServer::answering() {
    ThisConnection& t = this_connection;
    if (!t.server) return;
    t.stream->disarm();
    const std::lock_guard lock(t.server->mutex_);
    for (Connection& c : t.server->open_)
        if (c.id == t.id) c.answering = true;
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
    const std::uint64_t id = admit(peer_of(sock), sock);
    if (id == 0) {
        write_refusal(sock, 503, "too many connections: the server is answering others; try again");
        ::shutdown(sock, SHUT_RDWR);
        ::close(sock);
        return false;
    }
    GuardedStream stream(sock, kReadTimeout, kWriteTimeout);
    this_connection = {this, &stream, id, false};
    bool ok = true;
    for (std::size_t n = 0; n < kRequestsPerConnection && svr_sock_ != INVALID_SOCKET; ++n) {
        if (n > 0) {
            // Idle between requests: pushed out first when the server is full.
            {
                const std::lock_guard lock(mutex_);
                for (Connection& c : open_)
                    if (c.id == id) c.answering = false, c.since = Clock::now();
            }
            bool ready = false;
            for (auto until = Clock::now() + kKeepAliveIdle;
                 !ready && Clock::now() < until && svr_sock_ != INVALID_SOCKET;) {
                pollfd p{sock, POLLIN, 0};
                ready = ::poll(&p, 1, 100) > 0;
            }
            if (!ready) break;
        }
        stream.arm();
        this_connection.close_after = false;
        bool closed = false;
        try {  // a content provider runs outside httplib's routes' try: the connection ends, not the server
            ok = process_request(stream, n + 1 == kRequestsPerConnection, closed, nullptr);
        } catch (...) {
            ok = false;
        }
        if (!ok || closed || this_connection.close_after) break;
    }
    this_connection = {};
    release(id);
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return ok;
}

HttpRequest GuardedServer::request_of(const httplib::Request& req) {
    HttpRequest r;
    r.method = req.method;
    r.path = req.path;
    for (const auto& [k, v] : req.params) r.params.emplace(k, v);
    for (const auto& [k, v] : req.headers) {
        std::string name = k;
        std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
        r.headers.emplace(std::move(name), v);
    }
    r.body = req.body;
    return r;
}

void GuardedServer::send(const HttpReply& reply, httplib::Response& res) {
    res.status = reply.status;
    res.set_content(reply.body, reply.content_type.c_str());
    // Never in another site's frame (a click on Record through an overlay), never sniffed
    // as another type, no address (with its token) passed on to another site.
    res.set_header("X-Frame-Options", "DENY");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("Cache-Control", "no-store");
}

}  // namespace kinedex::cli
