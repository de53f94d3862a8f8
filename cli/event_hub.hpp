// Server-sent events for the web pages: messages published by the live session's threads
// (the pipeline's sink thread, the pose viewer's thread) and read by every connected page,
// each at its own pace. Not on the per-frame path: the pipeline's rings stand between the
// two, so a slow page delays nobody; one that falls too far behind skips what it missed.
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace kinedex::cli {

class EventHub {
public:
    explicit EventHub(std::size_t kept = 4096) : kept_(kept) {}
    // One event, as `event: NAME` and `data: JSON` (the text/event-stream format).
    void publish(std::string_view event, const nlohmann::json& data);
    // The sequence number of the next message: a page starts reading there.
    std::uint64_t head() const;
    // The messages from `seq` on (seq advances past them), waiting up to `timeout` for one;
    // none after close().
    std::vector<std::string> next(std::uint64_t& seq, std::chrono::milliseconds timeout);
    void close();
    bool closed() const;

private:
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<std::string> messages_;  // messages_[i] has sequence number first_ + i
    std::uint64_t first_ = 0;
    std::size_t kept_;
    bool closed_ = false;
};

std::string sse_message(std::string_view event, const nlohmann::json& data);

}  // namespace kinedex::cli
