// Frame numbers for a sender that numbers nothing (VMC, Axis): the features' windows are
// in frames of the stream's nominal rate, so each frame gets the number of the rate's tick
// it belongs to (docs/design.md, "Live input"). From the sender's own clock when it sends
// one (VMC's /VMC/Ext/T, the Axis binary header's sequence); otherwise frames are counted
// as they come. Arrival times cannot tell a lost frame from a late one: a receiver held up
// for a moment reads a burst of delayed frames, and numbering them by arrival counted
// frames as lost that came (docs/design.md has the figures).
//
// The sender's clock is believed only so far (docs/devices.md, "Limits"): one datagram
// saying T = 2000 must not make 2000 s of frames to fill. A gap between two frames counts
// as lost frames only when it is at most kMaxJumpS of the sender's clock, and when the
// stream's lost frames all told still fit in the time it has been arriving (plus that
// bound). A jump past either is a new run: the frame takes the next number, nothing is
// counted lost, and the jump is counted. A clock that goes back more than kMaxJumpS (a
// sender restarted) starts a new run too.
#pragma once
#include <cmath>
#include <cstdint>

namespace kinedex::drivers {

class FrameClock {
public:
    // The largest jump of the sender's clock filled with lost frames: the length of a
    // silence (SourceWatch), after which a stream starts a new run anyway.
    static constexpr double kMaxJumpS = 1.0;

    explicit FrameClock(double fps) : fps_(fps) {}
    double fps() const { return fps_; }
    // The number of a frame, or -1 for one older than the last (late: reordered or
    // duplicated). sender_time: seconds, or NaN when the sender sends no clock; an infinite
    // one is no clock either (it would make the run's origin infinite).
    std::int64_t number(std::int64_t arrival_ns, double sender_time) {
        if (first_arrival_ns_ < 0) first_arrival_ns_ = arrival_ns;
        std::int64_t n = last_ + 1;
        if (std::isfinite(sender_time)) {
            // A stream resumed after silence, or a new sender, goes on from the next number.
            const bool silent = last_ >= 0 && arrival_ns - last_arrival_ns_ > kSilence_ns;
            if (last_ < 0 || silent || restart_) start_run(sender_time);
            restart_ = false;
            if (sender_time < last_time_ - kMaxJumpS) {
                count_jump(sender_time);
                start_run(sender_time);
            }
            // In floating point first: a clock of 1e30 must not overflow the number.
            const double at = std::round((sender_time - origin_s_) * fps_);
            const double gap = at - static_cast<double>(last_) - 1;
            if (gap > 0 && !believable(gap, arrival_ns)) {
                count_jump(sender_time);
                start_run(sender_time);
                n = last_ + 1;
            } else {
                n = static_cast<std::int64_t>(at);
            }
            last_time_ = sender_time;
        }
        if (n <= last_) {
            ++late_;
            return -1;
        }
        if (last_ >= 0) lost_ += n - last_ - 1;
        last_ = n;
        last_arrival_ns_ = arrival_ns;
        return n;
    }
    // The next frame goes on from the next number whatever its clock (a new sender).
    void restart() { restart_ = true; }
    std::int64_t lost() const { return lost_; }
    std::int64_t late() const { return late_; }
    std::int64_t jumps() const { return jumps_; }
    // The last jump of the sender's clock, seconds (negative: back).
    double last_jump_s() const { return last_jump_s_; }

private:
    static constexpr std::int64_t kSilence_ns = 1'000'000'000;
    void start_run(double sender_time) {
        origin_s_ = sender_time - static_cast<double>(last_ + 1) / fps_;
        last_time_ = sender_time;
    }
    void count_jump(double sender_time) {
        ++jumps_;
        last_jump_s_ = sender_time - last_time_;
    }
    bool believable(double gap, std::int64_t arrival_ns) const {
        const double bound = kMaxJumpS * fps_;
        const double arrived = static_cast<double>(arrival_ns - first_arrival_ns_) * 1e-9 * fps_;
        return gap <= bound && static_cast<double>(lost_) + gap <= arrived + bound;
    }
    double fps_;
    std::int64_t last_ = -1, last_arrival_ns_ = 0, first_arrival_ns_ = -1, lost_ = 0, late_ = 0, jumps_ = 0;
    double origin_s_ = 0, last_time_ = 0, last_jump_s_ = 0;
    bool restart_ = false;
};

}  // namespace kinedex::drivers
