#pragma once
// Vector kernels behind quant_encode/quant_decode, chosen at run time so one
// binary runs on any x86-64 and uses AVX2 where the CPU has it.

#include <cstdint>
#include <span>

#include "common/image/image.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec::kernels {

bool have_avx2();
void quant24_encode_avx2(ImageView<const float> depth, DepthConvention convention, std::span<std::uint8_t> out);
void quant24_decode_avx2(std::span<const std::uint8_t> in, DepthConvention convention, ImageView<float> depth);

}  // namespace hrr::protocol::codec::kernels
