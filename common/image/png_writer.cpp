#include "common/image/png_writer.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

namespace hrr {

namespace {

void append_to_vector(png_structp png, png_bytep data, png_size_t size) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + size);
}

}  // namespace

std::vector<std::uint8_t> encode_png(ImageView<const Rgba8> rgba, int zlib_level) {
    std::vector<std::uint8_t> out;
    out.reserve(std::size_t(rgba.width) * std::size_t(rgba.height) + 1024);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        throw std::runtime_error("libpng failed to encode an image");
    }
    png_set_write_fn(png, &out, append_to_vector, nullptr);
    png_set_compression_level(png, std::clamp(zlib_level, 0, 9));
    png_set_IHDR(png, info, png_uint_32(rgba.width), png_uint_32(rgba.height), 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < rgba.height; ++y) png_write_row(png, reinterpret_cast<png_const_bytep>(rgba.row(y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return out;
}

void write_png(const std::filesystem::path& path, ImageView<const Rgba8> rgba) {
    const std::vector<std::uint8_t> bytes = encode_png(rgba);
    std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), std::fclose);
    if (!file || std::fwrite(bytes.data(), 1, bytes.size(), file.get()) != bytes.size() || std::fflush(file.get()) != 0)
        throw std::runtime_error("cannot write " + path.string());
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
