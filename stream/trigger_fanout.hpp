// Between the per-frame stage and the sinks, triggers travel a template at a time: one
// event stands for every pattern that shares the template (a gesture driving many cues),
// and the sink thread expands it, so the per-frame stage's cost follows the templates that
// fire, not the patterns. The sinks still see one trigger per pattern, in pattern order
// within a frame, as the offline search lists them.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/pattern_bank.hpp"
#include "stream/frame.hpp"

namespace kinedex::stream {

// A template that fired on a frame; template_index -1: the frame's last event.
struct TemplateFire {
    std::int32_t template_index = 0;
    std::int64_t frame = 0;
    std::int64_t arrival_ns = 0;
    float score = 0;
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
        if (!pending_.empty() && (e.template_index < 0 || e.frame != frame_)) flush(deliver);
        if (e.template_index < 0) return;
        frame_ = e.frame;
        ++templates_;
        for (int pattern : bank_.members(e.template_index))
            pending_.push_back(Trigger{pattern, e.frame, static_cast<double>(e.frame) / fps_, e.arrival_ns, e.score});
    }
    // deliver(trigger, i): the frame's i-th trigger.
    template <class Deliver>
    void flush(Deliver&& deliver) {
        // One template's members come in pattern order already; several interleave.
        if (templates_ > 1)
            std::sort(pending_.begin(), pending_.end(),
                      [](const Trigger& a, const Trigger& b) { return a.pattern < b.pattern; });
        for (std::size_t i = 0; i < pending_.size(); ++i) deliver(pending_[i], i);
        pending_.clear();
        templates_ = 0;
    }

private:
    const PatternBank& bank_;
    double fps_;
    std::int64_t frame_ = -1;
    int templates_ = 0;  // templates in pending_
    std::vector<Trigger> pending_;
};

}  // namespace kinedex::stream
