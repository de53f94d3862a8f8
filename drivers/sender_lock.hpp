// One sender per stream. A UDP port hears anyone who can reach it: a second tracker left
// on, a spoofer, a flood from fresh source ports. The first sender heard (or the one the
// device URI names with ?sender=) owns the stream until it has been silent for
// kReleaseNs; datagrams from any other address are counted and dropped before they are
// decoded, so they cannot mix into the owner's frames. An owner changes at most once per
// kReleaseNs, which bounds the "connected" events a flood can cause.
#pragma once
#include <cstdint>

#include "kinedex/drivers/sender_address.hpp"

namespace kinedex::drivers {

class SenderLock {
public:
    // Longer than a silence (SourceWatch, 1 s), so that "silent" comes first; short beside
    // a tracker's restart (seconds), which then is heard again at once.
    static constexpr std::int64_t kReleaseNs = 2'000'000'000;

    enum class Verdict {
        owner,    // from the stream's sender
        taken,    // from a new sender, now the stream's (the first, or after the last fell silent)
        refused,  // from another sender while the owner is heard (or not the URI's ?sender=)
    };
    // pinned: only senders matching it (sender_matches) may own the stream; empty: any.
    explicit SenderLock(SenderAddress pinned = {}) : pinned_(pinned) {}

    Verdict admit(const SenderAddress& from, std::int64_t now_ns) {
        if (!owner_.empty() && from == owner_) {
            last_ns_ = now_ns;
            return Verdict::owner;
        }
        const bool may_own = pinned_.empty() || sender_matches(pinned_, from);
        if (may_own && (owner_.empty() || now_ns - last_ns_ > kReleaseNs)) {
            previous_ = owner_;
            owner_ = from;
            last_ns_ = now_ns;
            return Verdict::taken;
        }
        ++refused_;
        last_refused_ = from;
        return Verdict::refused;
    }
    const SenderAddress& owner() const { return owner_; }
    const SenderAddress& previous_owner() const { return previous_; }  // empty for the first
    const SenderAddress& pinned() const { return pinned_; }
    std::int64_t refused() const { return refused_; }  // datagrams
    const SenderAddress& last_refused() const { return last_refused_; }

private:
    SenderAddress pinned_, owner_, previous_, last_refused_;
    std::int64_t last_ns_ = 0, refused_ = 0;
};

}  // namespace kinedex::drivers
