#pragma once
// The uncompressed codecs: RGBA8, F32 (little-endian) and U24 (PROTOCOL.md §4).

#include <cstdint>
#include <span>
#include <vector>

#include "common/image/image.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

// Encoders write exactly w·h·(4, 4, 3) bytes to `out`, which must hold them.
void rgba8_encode(ImageView<const Rgba8> rgba, std::span<std::uint8_t> out);
void rgba8_decode(std::span<const std::uint8_t> in, ImageView<Rgba8> rgba);
void f32_encode(ImageView<const float> depth, std::span<std::uint8_t> out);
void f32_decode(std::span<const std::uint8_t> in, ImageView<float> depth);
void u24_encode(ImageView<const float> depth, DepthConvention convention, std::span<std::uint8_t> out);
void u24_decode(std::span<const std::uint8_t> in, ImageView<float> depth);

}  // namespace hrr::protocol::codec
