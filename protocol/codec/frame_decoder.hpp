#pragma once
// Decodes a frame's tiles in parallel into each view's colour and depth
// buffers. BACKGROUND tiles are filled with the frame's background colour and
// the far depth; UNCHANGED tiles leave the buffer as the previous frame left
// it, so the caller keeps one buffer pair per view across frames.

#include <functional>
#include <optional>
#include <span>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "protocol/error.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

struct ViewTarget {
    ImageView<Rgba8> color;
    ImageView<float> depth;
    DepthConvention convention = DepthConvention::standard;
    Rgba8 background;
};

Rgba8 to_rgba8(const std::array<float, 4>& color);

// The error of the first bad tile in `tiles` (9 for data that does not decode,
// 6 for a tile outside its target, of its own layer), after every tile was
// tried; tiles of one view and layer that overlap are refused (6) before any
// tile is decoded, so no two threads ever write the same pixels.
std::optional<std::size_t> first_overlapping_tile(std::span<const Tile> tiles);
// Decodes every tile into its view's target.
std::optional<ProtocolError> decode_tiles(ThreadPool& pool, std::span<const Tile> tiles,
                                          const std::function<ViewTarget*(std::uint16_t view_id)>& target_of);

}  // namespace hrr::protocol::codec
