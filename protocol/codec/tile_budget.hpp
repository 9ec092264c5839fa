#pragma once
// How big a TILE can get, so that a server never sends a message over the
// client's max_payload (PROTOCOL.md §2): the worst case of each codec for a
// w × h tile, and the largest tile size (a multiple of 16, at most the one
// asked for) whose every tile fits. The entropy stage never adds bytes: a tile
// it would make bigger goes without it (tile_codec.hpp).

#include <cstddef>
#include <cstdint>
#include <optional>

#include "protocol/codec/tile_codec.hpp"

namespace hrr::protocol::codec {

// TILE payload bytes before the data: frame_id … data_size.
constexpr std::size_t tile_fields_bytes = 32;

// The most data bytes one layer's codec can produce for a w × h tile.
std::size_t max_tile_data(const LayerEncoding& encoding, int width, int height);

// The largest tile size ≤ settings.tile_size, a multiple of 16, for which a
// colour or depth TILE of any content stays within max_payload; nullopt when
// not even 16 fits (no legal max_payload is that small).
std::optional<std::uint16_t> tile_size_within(const CodecSettings& settings, std::uint32_t max_payload);

}  // namespace hrr::protocol::codec
