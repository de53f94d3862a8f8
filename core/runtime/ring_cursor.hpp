// Where the current frame goes in a ring of trailing frames, and how many frames before it
// the ring holds: both bounded by the ring's size, so that a stream of any length (days at
// 10 kHz) keeps its indices in range. The trackers' windows are at most size - 1 frames, so
// min(held(), window) is what min(frames seen, window) would be.
#pragma once
#include <cassert>

namespace kinedex {

class RingCursor {
public:
    void reset(int size) {
        assert(size > 0);
        size_ = size, slot_ = 0, held_ = 0;
    }
    // The current frame's slot.
    int slot() const { return slot_; }
    // Frames before the current one still in the ring (at most size - 1).
    int held() const { return held_; }
    // The slot of the frame k frames before the current one, 0 <= k <= held().
    int back(int k) const {
        assert(k >= 0 && k <= held_);
        const int i = slot_ - k;
        return i < 0 ? i + size_ : i;
    }
    // On to the next frame.
    void advance() {
        slot_ = slot_ + 1 == size_ ? 0 : slot_ + 1;
        if (held_ < size_ - 1) ++held_;
    }

private:
    int size_ = 1, slot_ = 0, held_ = 0;
};

}  // namespace kinedex
