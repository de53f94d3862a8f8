// A small RGB canvas with text, written as PNG through libpng.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace kinedex::cli {

struct Rgb {
    std::uint8_t r, g, b;
};

class Raster {
public:
    Raster(int width, int height, Rgb background);
    int width() const { return w_; }
    int height() const { return h_; }
    void fill(int x, int y, int w, int h, Rgb c);
    void text(int x, int y, const std::string& s, Rgb c);  // 6 px per character, 7 px high
    // Writes atomically (temporary file, then rename); throws InputError naming the path.
    void write_png(const std::string& path) const;

private:
    int w_, h_;
    std::vector<std::uint8_t> px_;
};

}  // namespace kinedex::cli
