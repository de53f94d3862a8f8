#include "drivers/file_replay.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace kinedex::drivers {

FileReplaySource::FileReplaySource(Motion motion, double speed, UpAxis up)
    : motion_(std::move(motion)), speed_(speed), setup_(stream::setup_for(motion_, up)) {
    if (motion_.skeleton.channel_count > stream::kMaxChannels)
        throw std::invalid_argument(motion_.path + ": " + std::to_string(motion_.skeleton.channel_count) +
                                    " channels, the pipeline carries at most " + std::to_string(stream::kMaxChannels));
}

void FileReplaySource::run(stream::FramePort& out, const std::atomic<bool>& stop) {
    using clock = std::chrono::steady_clock;
    // Paced, a frame at a time, each when its time comes; at full speed, blocks of frames
    // (their kinematics in vector lanes).
    const int block = speed_ > 0 ? 1 : stream::FramePort::kBlock;
    std::array<stream::SkeletonFrame, stream::FramePort::kBlock> frames;
    for (auto& f : frames) f.channel_count = motion_.skeleton.channel_count;
    const auto start = clock::now();
    for (int i = 0; i < motion_.frames && !stop.load(std::memory_order_relaxed); i += block) {
        if (speed_ > 0)
            std::this_thread::sleep_until(start + std::chrono::duration_cast<clock::duration>(
                                                      std::chrono::duration<double>(i / (motion_.fps * speed_))));
        const int count = std::min(block, motion_.frames - i);
        for (int l = 0; l < count; ++l) {
            const float* row = motion_.frame(i + l);
            std::copy(row, row + frames[l].channel_count, frames[l].channels.begin());
            frames[l].index = i + l;
        }
        if (count == 1)
            out.push(frames[0]);
        else
            out.push_block(frames.data(), count);
    }
}

}  // namespace kinedex::drivers
