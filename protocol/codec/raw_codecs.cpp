#include "protocol/codec/raw_codecs.hpp"

#include <bit>
#include <cstring>
#include <stdexcept>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/depth_quant_kernels.hpp"

namespace hrr::protocol::codec {

namespace {
void require(std::span<std::uint8_t> out, std::size_t bytes) {
    if (out.size() < bytes) throw std::length_error("raw codec output buffer too small");
}
// A decoder's input must be exactly the view's pixels: a short one would be read
// past its end, a long one means the sender and we disagree about the tile.
template <class T>
bool holds_exactly(std::span<const std::uint8_t> in, const ImageView<T>& view, std::size_t bytes_per_pixel) {
    return in.size() == view.pixel_count() * bytes_per_pixel;
}
}  // namespace

void rgba8_encode(ImageView<const Rgba8> rgba, std::span<std::uint8_t> out) {
    const std::size_t row_bytes = std::size_t(rgba.width) * rgba8_bytes_per_pixel;
    require(out, row_bytes * std::size_t(rgba.height));
    std::size_t at = 0;
    for (int y = 0; y < rgba.height; ++y, at += row_bytes) std::memcpy(out.data() + at, rgba.row(y), row_bytes);
}

bool rgba8_decode(std::span<const std::uint8_t> in, ImageView<Rgba8> rgba) {
    if (!holds_exactly(in, rgba, rgba8_bytes_per_pixel)) return false;
    const std::size_t row_bytes = std::size_t(rgba.width) * rgba8_bytes_per_pixel;
    for (int y = 0; y < rgba.height; ++y) std::memcpy(rgba.row(y), in.data() + row_bytes * std::size_t(y), row_bytes);
    return true;
}

void f32_encode(ImageView<const float> depth, std::span<std::uint8_t> out) {
    require(out, depth.pixel_count() * f32_bytes_per_pixel);
    std::size_t at = 0;
    for (int y = 0; y < depth.height; ++y) {
        const float* row = depth.row(y);
        if constexpr (std::endian::native == std::endian::little) {
            std::memcpy(out.data() + at, row, std::size_t(depth.width) * f32_bytes_per_pixel);
            at += std::size_t(depth.width) * f32_bytes_per_pixel;
        } else {
            for (int x = 0; x < depth.width; ++x) {
                const auto bits = std::bit_cast<std::uint32_t>(row[x]);
                for (int i = 0; i < 4; ++i) out[at++] = static_cast<std::uint8_t>(bits >> (8 * i));
            }
        }
    }
}

bool f32_decode(std::span<const std::uint8_t> in, ImageView<float> depth) {
    if (!holds_exactly(in, depth, f32_bytes_per_pixel)) return false;
    std::size_t at = 0;
    for (int y = 0; y < depth.height; ++y) {
        float* row = depth.row(y);
        if constexpr (std::endian::native == std::endian::little) {
            std::memcpy(row, in.data() + at, std::size_t(depth.width) * f32_bytes_per_pixel);
            at += std::size_t(depth.width) * f32_bytes_per_pixel;
        } else {
            for (int x = 0; x < depth.width; ++x, at += 4)
                row[x] = std::bit_cast<float>(std::uint32_t(in[at]) | std::uint32_t(in[at + 1]) << 8 |
                                              std::uint32_t(in[at + 2]) << 16 | std::uint32_t(in[at + 3]) << 24);
        }
    }
    return true;
}

namespace reference {

void u24_encode(ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
    require(out, depth.pixel_count() * u24_bytes_per_pixel);
    std::size_t at = 0;
    for (int y = 0; y < depth.height; ++y) {
        const float* row = depth.row(y);
        for (int x = 0; x < depth.width; ++x) {
            const std::uint32_t v = depth_to_level(row[x], c, u24_max);
            out[at++] = static_cast<std::uint8_t>(v);
            out[at++] = static_cast<std::uint8_t>(v >> 8);
            out[at++] = static_cast<std::uint8_t>(v >> 16);
        }
    }
}

bool u24_decode(std::span<const std::uint8_t> in, ImageView<float> depth) {
    if (!holds_exactly(in, depth, u24_bytes_per_pixel)) return false;
    std::size_t at = 0;
    for (int y = 0; y < depth.height; ++y) {
        float* row = depth.row(y);
        for (int x = 0; x < depth.width; ++x, at += 3)
            row[x] = level_to_depth(std::uint32_t(in[at]) | std::uint32_t(in[at + 1]) << 8 | std::uint32_t(in[at + 2]) << 16, u24_max);
    }
    return true;
}

}  // namespace reference

void u24_encode(ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
    if (!kernels::have_avx2()) return reference::u24_encode(depth, c, out);
    require(out, depth.pixel_count() * u24_bytes_per_pixel);
    kernels::u24_encode_avx2(depth, c, out.first(depth.pixel_count() * u24_bytes_per_pixel));
}

bool u24_decode(std::span<const std::uint8_t> in, ImageView<float> depth) {
    if (!kernels::have_avx2()) return reference::u24_decode(in, depth);
    if (!holds_exactly(in, depth, u24_bytes_per_pixel)) return false;
    kernels::u24_decode_avx2(in, depth);
    return true;
}

}  // namespace hrr::protocol::codec
