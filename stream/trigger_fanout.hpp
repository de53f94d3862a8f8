// Between the per-frame stage and the sinks, triggers travel a template at a time: one
// event stands for every pattern that shares the template (a gesture driving many cues),
// and the sink thread expands it, so the per-frame stage's cost follows the templates that
// fire, not the patterns (a segment pattern travels as an event of its own). The sinks
// still see one trigger per pattern, in pattern order within a frame, as the offline
// search lists them.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/runtime/pattern_bank.hpp"
#include "stream/frame.hpp"

namespace kinedex::stream {

// A template that fired on a frame, or (pattern >= 0) a segment pattern; neither: the
// frame's last event.
struct TemplateFire {
    std::int32_t template_index = 0;
    std::int64_t frame = 0;
    std::int64_t arrival_ns = 0;
    float score = 0;
    std::int32_t pattern = -1;
    bool end_of_frame() const { return template_index < 0 && pattern < 0; }
    // How many triggers the event stands for (for the drop counter).
    std::size_t triggers(const PatternBank& bank) const {
        return pattern >= 0 ? 1 : template_index >= 0 ? bank.members(template_index).size() : 0;
    }
};

// On the sink thread: collects a frame's template events, then hands deliver(trigger) one
// trigger per member pattern, in pattern order. Allocates only when constructed.
class TriggerFanOut {
public:
    TriggerFanOut(const PatternBank& bank, std::size_t patterns, double fps) : bank_(bank), fps_(fps) {
        pending_.reserve(patterns);
    }
    // A frame's events end with its marker, or at the next frame's first event (a live
    // stage may have dropped the marker), or at the end of the stream (flush).
    template <class Deliver>
    void add(const TemplateFire& e, Deliver&& deliver) {
        if (!pending_.empty() && (e.end_of_frame() || e.frame != frame_)) flush(deliver);
        if (e.end_of_frame()) return;
        frame_ = e.frame;
        ++events_;
        if (e.pattern >= 0) {
            pending_.push_back(Trigger{e.pattern, e.frame, static_cast<double>(e.frame) / fps_, e.arrival_ns, e.score});
            return;
        }
        for (int pattern : bank_.members(e.template_index))
            pending_.push_back(Trigger{pattern, e.frame, static_cast<double>(e.frame) / fps_, e.arrival_ns, e.score});
    }
    // deliver(trigger, i): the frame's i-th trigger.
    template <class Deliver>
    void flush(Deliver&& deliver) {
        // One event's triggers come in pattern order already; several interleave.
        if (events_ > 1)
            std::sort(pending_.begin(), pending_.end(),
                      [](const Trigger& a, const Trigger& b) { return a.pattern < b.pattern; });
        for (std::size_t i = 0; i < pending_.size(); ++i) deliver(pending_[i], i);
        pending_.clear();
        events_ = 0;
    }

private:
    const PatternBank& bank_;
    double fps_;
    std::int64_t frame_ = -1;
    int events_ = 0;  // events (templates or segment patterns) in pending_
    std::vector<Trigger> pending_;
};

}  // namespace kinedex::stream
