#include "kinedex/drivers/file_replay.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <thread>

#include "kinedex/core/offline/motion_setup.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/error.hpp"

namespace kinedex::drivers {

FileReplaySource::FileReplaySource(Motion motion, double speed, UpAxis up)
    : motion_(std::move(motion)), speed_(speed), setup_(setup_for(motion_, up)) {
    if (motion_.skeleton.channel_count > stream::kMaxChannels)
        throw Error(motion_.path + ": " + std::to_string(motion_.skeleton.channel_count) +
                    " channels, the pipeline carries at most " + std::to_string(stream::kMaxChannels));
}

void FileReplaySource::run(stream::FramePort& out, std::stop_token stop) {
    using clock = std::chrono::steady_clock;
    if (speed_ <= 0) {
        // Full speed: blocks of frames straight from the motion, which outlives the run
        // (their kinematics in vector lanes, some on the per-frame thread).
        const float* rows[stream::FramePort::kBlock];
        for (int i = 0; i < motion_.frames && !stop.stop_requested(); i += stream::FramePort::kBlock) {
            const int count = std::min(stream::FramePort::kBlock, motion_.frames - i);
            for (int l = 0; l < count; ++l) rows[l] = motion_.frame(i + l);
            out.push_rows_wait(std::span(rows, static_cast<std::size_t>(count)), motion_.skeleton.channel_count, i);
        }
        return;
    }
    // Paced, a frame at a time, each when its time comes.
    stream::SkeletonFrame frame;
    frame.channel_count = motion_.skeleton.channel_count;
    const auto start = clock::now();
    for (int i = 0; i < motion_.frames && !stop.stop_requested(); ++i) {
        std::this_thread::sleep_until(start + std::chrono::duration_cast<clock::duration>(
                                                  std::chrono::duration<double>(i / (motion_.fps * speed_))));
        const float* row = motion_.frame(i);
        std::copy(row, row + frame.channel_count, frame.channels.begin());
        frame.index = i;
        out.push_wait(frame);
    }
}

}  // namespace kinedex::drivers
