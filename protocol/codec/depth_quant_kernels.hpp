#pragma once
// The vector kernels behind U24, QUANT24 and QUANT16, chosen at run time so
// one binary runs on any x86-64 and uses AVX2 where the CPU has it, and the
// format constants that they and the plain reference share.

#include <cstdint>
#include <span>

#include "common/image/image.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/depth_quant.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

// PROTOCOL.md §4's constants of one QUANT format.
struct QuantFormat {
    std::uint32_t max_level;
    unsigned level_bits;       // max_level = 2^level_bits − 1
    unsigned weight_bits;
    std::uint32_t divisor;     // a ≤ b
    std::uint32_t bg_divisor;  // a > b
    std::uint32_t rounding;
    std::uint32_t bg_weight;
    unsigned end_bytes;
};

constexpr QuantFormat format_of(QuantKind kind) {
    return kind == QuantKind::q24 ? QuantFormat{u24_max, 24, 3, 7, 6, 3, 7, 3} : QuantFormat{u16_max, 16, 4, 15, 14, 7, 15, 2};
}

namespace reference {
// The weight the reference encoder gives a surface pixel at level v in a block with end points a and b.
std::uint32_t nearest_weight(QuantKind kind, std::uint32_t a, std::uint32_t b, std::uint32_t v);
}  // namespace reference

namespace kernels {

bool have_avx2();
// Sizes are the caller's to check: out and in hold exactly what the view's w×h needs.
void quant_encode_avx2(QuantKind kind, ImageView<const float> depth, DepthConvention convention, std::span<std::uint8_t> out);
void quant_decode_avx2(QuantKind kind, std::span<const std::uint8_t> in, DepthConvention convention, ImageView<float> depth);
void u24_encode_avx2(ImageView<const float> depth, DepthConvention convention, std::span<std::uint8_t> out);
void u24_decode_avx2(std::span<const std::uint8_t> in, ImageView<float> depth);

}  // namespace kernels
}  // namespace hrr::protocol::codec
