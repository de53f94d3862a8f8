// Shared by the live-input tests: a Unity T-pose, a port that records what a source
// delivers, and OSC packets written by hand (an encoder independent of the decoder's, for
// the layouts other senders use: nested bundles, integer arguments, extra arguments).
#pragma once
#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "kinedex/sim/vmc_performer.hpp"
#include "kinedex/stream/source.hpp"

namespace kinedex::test {

// A Unity avatar in a T-pose, facing +Z, its left at -X (Unity's axes), metres.
sim::VmcFramePoses unity_t_pose();

// Records what a source delivers.
class CapturePort final : public stream::FramePort {
public:
    bool try_push(stream::SkeletonFrame& f) override { return push_wait(f); }
    bool push_wait(stream::SkeletonFrame& f) override {
        std::lock_guard lock(mutex_);
        frames_.push_back(f);
        return true;
    }
    std::vector<stream::SkeletonFrame> frames() const {
        std::lock_guard lock(mutex_);
        return frames_;
    }
    std::size_t size() const {
        std::lock_guard lock(mutex_);
        return frames_.size();
    }

private:
    mutable std::mutex mutex_;
    std::vector<stream::SkeletonFrame> frames_;
};

// Runs a source into a capture until `count` frames came (or `patience` passed).
std::vector<stream::SkeletonFrame> capture(stream::Source& source, std::size_t count,
                                           std::chrono::milliseconds patience = std::chrono::seconds(10));

// The events a source reports, kept in order (thread-safe).
struct EventLog {
    mutable std::mutex mutex;
    std::vector<stream::SourceEvent> events;
    void attach(stream::Source& source);
    std::vector<std::string> kinds() const;
    int count(const std::string& kind) const;
    std::string detail_of(const std::string& kind) const;  // the last one's
};

// OSC 1.0 written by hand: a message's arguments, and bundles of messages and bundles.
using OscArgument = std::variant<float, std::int32_t, std::string>;
std::vector<std::uint8_t> osc_message(const std::string& address, const std::vector<OscArgument>& arguments);
std::vector<std::uint8_t> osc_bundle(const std::vector<std::vector<std::uint8_t>>& elements);
// /VMC/Ext/Bone/Pos (name, 3 position and 4 rotation floats).
std::vector<std::uint8_t> vmc_bone(const std::string& name, const UnityPose& pose);

// A counter of a source by name (-1 when it has none of that name).
std::int64_t counter(const stream::Source& source, const std::string& name);

}  // namespace kinedex::test
