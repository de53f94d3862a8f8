// A show's outputs behind its switches: the sinks a running show sends to (OSC, JSON lines,
// MIDI), handed each trigger only while the show is armed and the trigger's pattern is on;
// the continuous outputs only while armed. The sinks can be replaced while the stream
// runs (the page changes a target or a cue), and a pattern's cue fired by hand (the page's
// test button). A mutex guards the sinks: it is taken on the sink thread and the callers',
// never on the per-frame thread.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "kinedex/stream/sink.hpp"

namespace kinedex::stream {

class ArmedSinks final : public Sink {
public:
    explicit ArmedSinks(bool armed) : armed_(armed) {}
    // From now on these sinks, in place of the ones before; a sink the caller keeps too (a
    // show's MIDI port, open across changes) is shared. `under_lock`, when given, runs
    // while no sink is handed anything: for a change to a kept sink that must not meet a
    // trigger half-way.
    void set_sinks(std::vector<std::shared_ptr<Sink>> sinks, const std::function<void()>& under_lock = {});
    // Disarming sets every output that holds a value back to rest (Sink::rest: MIDI CCs to
    // 0): nothing is sent while disarmed, and nothing stays where the stream left it.
    void set_armed(bool armed);
    bool armed() const { return armed_.load(std::memory_order_acquire); }
    // The patterns (by name) whose triggers are not sent.
    void set_off(std::set<std::string> names);
    // `p`'s trigger handed to the sinks now, as if pattern `index` had fired at `t`
    // (false, nothing sent, while disarmed).
    bool fire(const Pattern& p, std::int32_t index, double t);
    std::int64_t sent() const { return sent_.load(); }          // triggers handed on
    std::int64_t withheld() const { return withheld_.load(); }  // disarmed, or their pattern off

    void trigger(const Trigger& t, const Pattern& p, double latency_us) override;
    void continuous(const Continuous& c, std::span<const Pattern> patterns) override;
    void patterns_changed(std::span<const Pattern> patterns) override;
    void finish(const Summary& s) override;

private:
    std::atomic<bool> armed_;
    std::mutex mutex_;  // the sinks and the names off
    std::vector<std::shared_ptr<Sink>> sinks_;
    std::set<std::string> off_;
    std::atomic<std::int64_t> sent_{0}, withheld_{0};
};

}  // namespace kinedex::stream
