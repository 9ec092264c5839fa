#pragma once
// QUANT24 and QUANT16 (PROTOCOL.md §4): 4×4 blocks of two end points and
// per-pixel interpolation weights, 12 bytes a block, with the far value
// reserved so that background stays exact.
//
// Error bound (asserted by the tests): in a block whose surface levels span S
// (max − min), every surface pixel decodes within ⌊S/14⌋ + 1 levels of its
// level for QUANT24 without background (⌊S/12⌋ + 1 with background), QUANT16
// within ⌊S/30⌋ + 1 (⌊S/28⌋ + 1). In depth, add one level for the mapping to
// levels and the float division back: |d' − d| ≤ (⌊S/14⌋ + 2) / (2²⁴ − 1).
// Background decodes exactly; surface never decodes as background.

#include <cstddef>
#include <cstdint>
#include <span>

#include "common/image/image.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

constexpr std::size_t quant_block_bytes = 12;
std::size_t quant_encoded_size(int width, int height);

enum class QuantKind { q24, q16 };

// Encodes a tile; out.size() must be quant_encoded_size(w, h).
void quant_encode(QuantKind kind, ImageView<const float> depth, DepthConvention convention, std::span<std::uint8_t> out);
// Decodes into a tile view of the same size: false, with nothing written,
// unless in.size() is quant_encoded_size(w, h) of the view.
[[nodiscard]] bool quant_decode(QuantKind kind, std::span<const std::uint8_t> in, DepthConvention convention, ImageView<float> depth);

// The plain, one-pixel-at-a-time implementation of the specification: what
// the fast kernels are tested against, byte for byte and bit for bit.
namespace reference {
void quant_encode(QuantKind kind, ImageView<const float> depth, DepthConvention convention, std::span<std::uint8_t> out);
[[nodiscard]] bool quant_decode(QuantKind kind, std::span<const std::uint8_t> in, DepthConvention convention, ImageView<float> depth);
}  // namespace reference

// Which kernels run U24, QUANT24 and QUANT16 on this machine ("avx2" or "scalar").
const char* depth_kernel_name();

}  // namespace hrr::protocol::codec
