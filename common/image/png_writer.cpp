#include "common/image/png_writer.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

namespace hrr {

void write_png(const std::filesystem::path& path, ImageView<const Rgba8> rgba) {
    std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), std::fclose);
    if (!file) throw std::runtime_error("cannot write " + path.string());
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        throw std::runtime_error("libpng failed writing " + path.string());
    }
    png_init_io(png, file.get());
    png_set_IHDR(png, info, png_uint_32(rgba.width), png_uint_32(rgba.height), 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < rgba.height; ++y) png_write_row(png, reinterpret_cast<png_const_bytep>(rgba.row(y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
}

void write_depth_png(const std::filesystem::path& path, ImageView<const float> depth, float far_value) {
    float lo = INFINITY, hi = -INFINITY;
    for (int y = 0; y < depth.height; ++y)
        for (int x = 0; x < depth.width; ++x) {
            const float d = depth.at(x, y);
            if (d == far_value || std::isnan(d)) continue;
            lo = std::min(lo, d);
            hi = std::max(hi, d);
        }
    Image<Rgba8> shown(depth.width, depth.height);
    for (int y = 0; y < depth.height; ++y)
        for (int x = 0; x < depth.width; ++x) {
            const float d = depth.at(x, y);
            if (d == far_value || std::isnan(d) || !(hi >= lo)) {
                shown.at(x, y) = Rgba8{40, 48, 64, 255};
                continue;
            }
            // Nearness, so that the reversed convention reads the same way.
            double t = hi > lo ? (d - lo) / double(hi - lo) : 0.0;
            if (far_value == 0.0f) t = 1.0 - t;
            const auto v = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - 0.85 * t)));
            shown.at(x, y) = Rgba8{v, v, v, 255};
        }
    write_png(path, shown.view());
}

}  // namespace hrr
