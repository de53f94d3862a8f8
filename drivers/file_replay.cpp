#include "drivers/file_replay.hpp"

#include <algorithm>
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
    stream::SkeletonFrame f;
    f.channel_count = motion_.skeleton.channel_count;
    const auto start = clock::now();
    for (int i = 0; i < motion_.frames && !stop.load(std::memory_order_relaxed); ++i) {
        if (speed_ > 0)
            std::this_thread::sleep_until(start + std::chrono::duration_cast<clock::duration>(
                                                      std::chrono::duration<double>(i / (motion_.fps * speed_))));
        const float* row = motion_.frame(i);
        std::copy(row, row + f.channel_count, f.channels.begin());
        f.index = i;
        out.push(f);
    }
}

}  // namespace kinedex::drivers
