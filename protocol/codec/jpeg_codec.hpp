#pragma once
// JPEG colour tiles through TurboJPEG: RGB is encoded, alpha decodes as 255.
// 4:4:4 is the default because chroma subsampling smears colours across depth
// edges that reprojection then pulls apart (000_… §3.4.2, figure 7).

#include <cstdint>
#include <span>
#include <vector>

#include "common/image/image.hpp"
#include "common/image/scratch_buffer.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

// Returns the size of the JPEG written to `out`.
std::size_t jpeg_encode(ImageView<const Rgba8> rgba, int quality, JpegSubsampling subsampling, ScratchBuffer& out);
// The most bytes jpeg_encode can write for a w × h tile (TurboJPEG's own bound).
std::size_t jpeg_max_size(int width, int height, JpegSubsampling subsampling);
// False when the stream is corrupt, not of the view's size, or not exactly one
// JPEG (SOI … EOI) with nothing after it.
bool jpeg_decode(std::span<const std::uint8_t> jpeg, ImageView<Rgba8> rgba);

}  // namespace hrr::protocol::codec
