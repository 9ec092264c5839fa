#pragma once
// The uncompressed codecs: RGBA8, F32 (little-endian) and U24 (PROTOCOL.md §4).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common/image/image.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

constexpr std::size_t rgba8_bytes_per_pixel = 4;
constexpr std::size_t f32_bytes_per_pixel = 4;
constexpr std::size_t u24_bytes_per_pixel = 3;

// Encoders write exactly w·h·(4, 4, 3) bytes to `out`, which must hold them.
// Decoders check their input themselves: false, with nothing written, unless
// `in` holds exactly the bytes of the view's w·h pixels.
void rgba8_encode(ImageView<const Rgba8> rgba, std::span<std::uint8_t> out);
[[nodiscard]] bool rgba8_decode(std::span<const std::uint8_t> in, ImageView<Rgba8> rgba);
void f32_encode(ImageView<const float> depth, std::span<std::uint8_t> out);
[[nodiscard]] bool f32_decode(std::span<const std::uint8_t> in, ImageView<float> depth);
void u24_encode(ImageView<const float> depth, DepthConvention convention, std::span<std::uint8_t> out);
[[nodiscard]] bool u24_decode(std::span<const std::uint8_t> in, ImageView<float> depth);

// The plain per-pixel U24 of the specification: what the vector kernels are
// tested against, byte for byte and bit for bit.
namespace reference {
void u24_encode(ImageView<const float> depth, DepthConvention convention, std::span<std::uint8_t> out);
[[nodiscard]] bool u24_decode(std::span<const std::uint8_t> in, ImageView<float> depth);
}  // namespace reference

}  // namespace hrr::protocol::codec
