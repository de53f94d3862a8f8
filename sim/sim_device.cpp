#include "kinedex/sim/sim_device.hpp"

#include <algorithm>
#include <thread>

#include "kinedex/firmware_host/device_skeleton.hpp"

namespace kinedex::sim {

SimDevice::SimDevice(Motion motion, bool z_up, double speed, Faults faults)
    : motion_(std::move(motion)), z_up_(z_up), speed_(speed), faults_(faults), rng_(faults.seed) {
    descriptor_ = proto::descriptor_for(motion_.skeleton, motion_.fps, z_up_, "kinedex sim suit");
}

void SimDevice::open() {
    if (clock::now() < away_until_) throw Error("device not present (simulated disconnect)");
    connected_ = true;
    streaming_ = false;
    out_.clear();
    from_host_.clear();
}

void SimDevice::close() {
    connected_ = false;
}

bool SimDevice::write(const std::uint8_t* data, std::size_t size) {
    if (!connected_) return false;
    from_host_.feed({data, size});
    proto::Message m;
    while (from_host_.next(m)) {
        scratch_.clear();
        if (m.type == proto::MessageType::hello) {
            proto::encode_descriptor(descriptor_, scratch_);
        } else if (m.type == proto::MessageType::start && !streaming_) {
            streaming_ = true;
            if (next_frame_ == 0) start_ = clock::now();
        } else if (m.type == proto::MessageType::stop) {
            streaming_ = false;
        }
        out_.insert(out_.end(), scratch_.begin(), scratch_.end());
    }
    return true;
}

void SimDevice::emit_frame(int i) {
    std::uniform_real_distribution<double> u(0, 1);
    ++counters_.frames;
    frame_.sequence = static_cast<std::uint32_t>(i);
    frame_.device_time_us = static_cast<std::uint64_t>(i * 1e6 / motion_.fps);
    proto::device_frame_for(motion_.skeleton, motion_.frame(i), frame_);
    scratch_.clear();
    proto::encode_frame(frame_, scratch_);
    if (u(rng_) < faults_.drop) {
        ++counters_.dropped;
        return;
    }
    if (u(rng_) < faults_.corrupt) {
        ++counters_.corrupted;
        scratch_[std::uniform_int_distribution<std::size_t>(0, scratch_.size() - 1)(rng_)] ^= 0x5a;
    }
    const int copies = u(rng_) < faults_.duplicate ? 2 : 1;
    if (copies == 2) ++counters_.duplicated;
    if (held_.empty() && u(rng_) < faults_.reorder) {
        ++counters_.reordered;
        held_ = scratch_;  // sent after the next frame
        return;
    }
    for (int c = 0; c < copies; ++c) out_.insert(out_.end(), scratch_.begin(), scratch_.end());
    if (!held_.empty()) {
        out_.insert(out_.end(), held_.begin(), held_.end());
        held_.clear();
    }
}

int SimDevice::read(std::uint8_t* buf, std::size_t capacity, int timeout_ms) {
    if (!connected_) return -1;
    const auto deadline = clock::now() + std::chrono::milliseconds(timeout_ms);
    while (out_.empty()) {
        if (!streaming_ || finished_) {
            if (clock::now() >= deadline) return 0;
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            continue;
        }
        if (!disconnected_once_ && faults_.disconnect_at_s >= 0 &&
            next_frame_ / motion_.fps >= faults_.disconnect_at_s) {
            // Gone: the frames of the outage are lost; the host must reopen and handshake again.
            disconnected_once_ = true;
            ++counters_.disconnects;
            connected_ = false;
            away_until_ = clock::now() + std::chrono::duration_cast<clock::duration>(
                                             std::chrono::duration<double>(faults_.reconnect_after_s));
            next_frame_ += static_cast<int>(faults_.reconnect_after_s * motion_.fps);
            return -1;
        }
        if (next_frame_ >= motion_.frames) {
            finished_ = true;
            scratch_.clear();
            proto::encode_stop(scratch_);
            out_.insert(out_.end(), scratch_.begin(), scratch_.end());
            break;
        }
        if (speed_ > 0) {
            std::uniform_real_distribution<double> jitter(0, faults_.jitter_ms / 1000.0);
            const double due = next_frame_ / (motion_.fps * speed_) + (faults_.jitter_ms > 0 ? jitter(rng_) : 0.0);
            const auto due_at =
                start_ + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(due));
            if (due_at > deadline) {
                std::this_thread::sleep_until(deadline);
                return 0;
            }
            std::this_thread::sleep_until(due_at);
        }
        emit_frame(next_frame_++);
    }
    const std::size_t n = std::min(capacity, out_.size());
    std::copy_n(out_.begin(), n, buf);
    out_.erase(out_.begin(), out_.begin() + static_cast<long>(n));
    return static_cast<int>(n);
}

}  // namespace kinedex::sim
