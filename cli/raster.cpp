#include "cli/raster.hpp"

#include <png.h>

#include <cstdio>
#include <filesystem>

#include "cli/bitmap_font.hpp"
#include "kinedex/core/offline/error.hpp"

namespace kinedex::cli {

Raster::Raster(int width, int height, Rgb bg)
    : w_(width), h_(height), px_(static_cast<std::size_t>(width) * height * 3) {
    fill(0, 0, width, height, bg);
}

void Raster::fill(int x, int y, int w, int h, Rgb c) {
    for (int yy = std::max(0, y); yy < std::min(h_, y + h); ++yy)
        for (int xx = std::max(0, x); xx < std::min(w_, x + w); ++xx) {
            std::uint8_t* p = &px_[(static_cast<std::size_t>(yy) * w_ + xx) * 3];
            p[0] = c.r, p[1] = c.g, p[2] = c.b;
        }
}

void Raster::text(int x, int y, const std::string& s, Rgb c) {
    for (std::size_t i = 0; i < s.size(); ++i) {
        auto g = glyph(s[i]);
        for (int r = 0; r < 7; ++r)
            for (int k = 0; k < 5; ++k)
                if (g[r] & (1u << (4 - k))) fill(x + static_cast<int>(i) * 6 + k, y + r, 1, 1, c);
    }
}

void Raster::write_png(const std::string& path) const {
    const std::string tmp = path + ".tmp";
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) fail_in_file(path, "cannot write file");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        std::fclose(f);
        std::remove(tmp.c_str());
        fail_in_file(path, "cannot encode PNG");
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, static_cast<png_uint_32>(w_), static_cast<png_uint_32>(h_), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h_; ++y) png_write_row(png, const_cast<png_bytep>(&px_[static_cast<std::size_t>(y) * w_ * 3]));
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    const bool ok = std::fclose(f) == 0;
    std::error_code ec;
    if (ok) std::filesystem::rename(tmp, path, ec);
    if (!ok || ec) {
        std::remove(tmp.c_str());
        fail_in_file(path, "cannot write file");
    }
}

}  // namespace kinedex::cli
