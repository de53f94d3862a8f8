#include "cli/feature_png.hpp"

#include <fmt/format.h>

#include <cmath>

#include "cli/raster.hpp"
#include "kinedex/core/offline/segmentation.hpp"

namespace kinedex::cli {

void write_feature_png(const std::string& path, std::span<const FrameCodes> features, double fps,
                       const std::string& title) {
    const int frames = static_cast<int>(features.size());
    // At most 2400 columns: longer motions put several frames in a column (a column is
    // black when the feature holds in any of its frames).
    const int per_col = std::max(1, (frames + 2399) / 2400);
    const int cols = (frames + per_col - 1) / per_col;
    const int left = 110, top = 20, row_h = 9, tick_h = 4, gap = 6;
    const int height = top + 31 * row_h + 3 * (tick_h + gap) + 24;
    Raster img(std::max(left + cols + 10, static_cast<int>(title.size()) * 6 + 10), height, {255, 255, 255});
    const Rgb black{0, 0, 0}, grey{170, 170, 170}, mark{200, 40, 40}, light{235, 235, 235};
    img.text(4, 5, title, black);
    int y = top;
    for (int s = 0; s < kSetCount; ++s) {
        const auto set = static_cast<FeatureSet>(s);
        for (int b = 0; b < kSetSize[s]; ++b) {
            img.text(4, y + 1, std::string(feature_name(set, b)), black);
            img.fill(left, y + row_h - 1, cols, 1, light);
            for (int c = 0; c < cols; ++c) {
                bool on = false;
                for (int f = c * per_col; f < std::min(frames, (c + 1) * per_col); ++f)
                    on = on || ((features[f][s] >> b) & 1);
                if (on) img.fill(left + c, y, 1, row_h - 1, black);
            }
            y += row_h;
        }
        for (const Segment& seg : segment(features, set)) img.fill(left + seg.start / per_col, y + 1, 1, tick_h, mark);
        img.text(left - 40, y - 1, std::string(kSetNames[s]), mark);
        y += tick_h + gap;
    }
    // Time axis: a tick per second (or per 10 s for long motions).
    const double seconds = frames / fps;
    const int step = seconds > 60 ? 10 : seconds > 20 ? 5 : 1;
    img.fill(left, y, cols, 1, grey);
    for (int t = 0; t <= static_cast<int>(seconds); t += step) {
        int x = left + static_cast<int>(std::lround(t * fps / per_col));
        img.fill(x, y, 1, 4, black);
        img.text(x - 2, y + 6, fmt::format("{}", t), black);
    }
    img.text(left + cols - 6, y + 6 + 9 > height - 7 ? y + 6 : y + 6, "s", black);
    img.write_png(path);
}

}  // namespace kinedex::cli
