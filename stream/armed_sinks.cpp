#include "kinedex/stream/armed_sinks.hpp"

#include <chrono>

namespace kinedex::stream {

void ArmedSinks::set_sinks(std::vector<std::shared_ptr<Sink>> sinks, const std::function<void()>& under_lock) {
    std::vector<std::shared_ptr<Sink>> old;
    {
        const std::lock_guard lock(mutex_);
        if (under_lock) under_lock();
        old.swap(sinks_);
        sinks_ = std::move(sinks);
    }
    // The old ones no one keeps close (their sockets) outside the lock, when `old` goes.
}

void ArmedSinks::set_armed(bool armed) {
    const std::lock_guard lock(mutex_);  // a tick under way ends first: no CC moves after the rest
    if (armed_.exchange(armed, std::memory_order_acq_rel) && !armed)
        for (auto& s : sinks_) s->rest();
}

void ArmedSinks::set_off(std::set<std::string> names) {
    const std::lock_guard lock(mutex_);
    off_ = std::move(names);
}

bool ArmedSinks::fire(const Pattern& p, std::int32_t index, double t) {
    if (!armed()) return false;
    const std::int64_t now =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
            .count();
    const std::lock_guard lock(mutex_);
    for (auto& s : sinks_) s->trigger(Trigger{index, -1, t, now, 0.0f, {}}, p, 0);
    ++sent_;
    return true;
}

void ArmedSinks::trigger(const Trigger& t, const Pattern& p, double latency_us) {
    const std::lock_guard lock(mutex_);
    if (!armed() || off_.count(p.name)) return void(++withheld_);
    for (auto& s : sinks_) s->trigger(t, p, latency_us);
    ++sent_;
}

void ArmedSinks::continuous(const Continuous& c, std::span<const Pattern> patterns) {
    if (!armed()) return;
    const std::lock_guard lock(mutex_);
    if (!armed()) return;  // disarmed meanwhile: its rest came first
    for (auto& s : sinks_) s->continuous(c, patterns);
}

void ArmedSinks::patterns_changed(std::span<const Pattern> patterns) {
    const std::lock_guard lock(mutex_);
    for (auto& s : sinks_) s->patterns_changed(patterns);
}

void ArmedSinks::finish(const Summary& s) {
    const std::lock_guard lock(mutex_);
    for (auto& k : sinks_) k->finish(s);
}

}  // namespace kinedex::stream
