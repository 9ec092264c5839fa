#pragma once
// ZFP depth tiles: one zfp stream with its full header (2-D float array w×h).
//
// CODEC_SETTINGS.zfp_parameter selects zfp's mode (docs/protocol-notes.md):
//   p = 0          reversible (lossless)
//   0 < p < 1      fixed accuracy, absolute error tolerance p
//   p ≥ 1          fixed precision, round(p) bits (at most 64)
//   p < 0          fixed rate, −p compressed bits per value
// The decoder needs none of this: the stream's header carries the mode.

#include <cstdint>
#include <span>
#include <vector>

#include "common/image/image.hpp"
#include "common/image/scratch_buffer.hpp"

namespace hrr::protocol::codec {

// Returns the size of the stream written to `out`.
std::size_t zfp_encode(ImageView<const float> depth, double parameter, ScratchBuffer& out);
// False when the stream is corrupt, not float, not 2-D, not of the view's size,
// shorter than its header's mode needs or followed by bytes it does not use.
bool zfp_decode(std::span<const std::uint8_t> stream, ImageView<float> depth);

}  // namespace hrr::protocol::codec
