#include "protocol/codec/raw_codecs.hpp"

#include <bit>
#include <cstring>
#include <stdexcept>

#include "protocol/codec/depth_levels.hpp"

namespace hrr::protocol::codec {

namespace {
void require(std::span<std::uint8_t> out, std::size_t bytes) {
    if (out.size() < bytes) throw std::length_error("raw codec output buffer too small");
}
}  // namespace

void rgba8_encode(ImageView<const Rgba8> rgba, std::span<std::uint8_t> out) {
    const std::size_t row_bytes = std::size_t(rgba.width) * 4;
    require(out, row_bytes * std::size_t(rgba.height));
    std::size_t at = 0;
    for (int y = 0; y < rgba.height; ++y, at += row_bytes) std::memcpy(out.data() + at, rgba.row(y), row_bytes);
}

void rgba8_decode(std::span<const std::uint8_t> in, ImageView<Rgba8> rgba) {
    const std::size_t row_bytes = std::size_t(rgba.width) * 4;
    for (int y = 0; y < rgba.height; ++y) std::memcpy(rgba.row(y), in.data() + row_bytes * std::size_t(y), row_bytes);
}

void f32_encode(ImageView<const float> depth, std::span<std::uint8_t> out) {
    require(out, std::size_t(depth.width) * std::size_t(depth.height) * 4);
    std::size_t at = 0;
    for (int y = 0; y < depth.height; ++y) {
        const float* row = depth.row(y);
        if constexpr (std::endian::native == std::endian::little) {
            std::memcpy(out.data() + at, row, std::size_t(depth.width) * 4);
            at += std::size_t(depth.width) * 4;
        } else {
            for (int x = 0; x < depth.width; ++x) {
                const auto bits = std::bit_cast<std::uint32_t>(row[x]);
                for (int i = 0; i < 4; ++i) out[at++] = static_cast<std::uint8_t>(bits >> (8 * i));
            }
        }
    }
}

void f32_decode(std::span<const std::uint8_t> in, ImageView<float> depth) {
    std::size_t at = 0;
    for (int y = 0; y < depth.height; ++y) {
        float* row = depth.row(y);
        if constexpr (std::endian::native == std::endian::little) {
            std::memcpy(row, in.data() + at, std::size_t(depth.width) * 4);
            at += std::size_t(depth.width) * 4;
        } else {
            for (int x = 0; x < depth.width; ++x, at += 4)
                row[x] = std::bit_cast<float>(std::uint32_t(in[at]) | std::uint32_t(in[at + 1]) << 8 |
                                              std::uint32_t(in[at + 2]) << 16 | std::uint32_t(in[at + 3]) << 24);
        }
    }
}

void u24_encode(ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
    require(out, std::size_t(depth.width) * std::size_t(depth.height) * 3);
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

void u24_decode(std::span<const std::uint8_t> in, ImageView<float> depth) {
    std::size_t at = 0;
    for (int y = 0; y < depth.height; ++y) {
        float* row = depth.row(y);
        for (int x = 0; x < depth.width; ++x, at += 3)
            row[x] = level_to_depth(std::uint32_t(in[at]) | std::uint32_t(in[at + 1]) << 8 | std::uint32_t(in[at + 2]) << 16, u24_max);
    }
}

}  // namespace hrr::protocol::codec
