#include "cli/event_hub.hpp"

#include <algorithm>

#include "cli/http_guard.hpp"

namespace kinedex::cli {

std::string sse_message(std::string_view event, const nlohmann::json& data) {
    // The text escapes newlines, so the data is one line; a device's bytes that are not
    // UTF-8 (a bone name from the network) are replaced, never thrown over.
    return "event: " + std::string(event) + "\ndata: " + json_text(data) + "\n\n";
}

void EventHub::publish(std::string_view event, const nlohmann::json& data) {
    std::string message = sse_message(event, data);
    {
        const std::lock_guard lock(mutex_);
        messages_.push_back(std::move(message));
        if (messages_.size() > kept_) {
            messages_.pop_front();
            ++first_;
        }
    }
    changed_.notify_all();
}

std::uint64_t EventHub::head() const {
    const std::lock_guard lock(mutex_);
    return first_ + messages_.size();
}

std::vector<std::string> EventHub::next(std::uint64_t& seq, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return closed_ || seq < first_ + messages_.size(); });
    std::vector<std::string> out;
    if (closed_) return out;
    seq = std::max(seq, first_);  // too far behind: what was dropped is skipped
    for (; seq < first_ + messages_.size(); ++seq) out.push_back(messages_[static_cast<std::size_t>(seq - first_)]);
    return out;
}

void EventHub::close() {
    {
        const std::lock_guard lock(mutex_);
        closed_ = true;
    }
    changed_.notify_all();
}

bool EventHub::closed() const {
    const std::lock_guard lock(mutex_);
    return closed_;
}

}  // namespace kinedex::cli
