#pragma once
// A tile decoded and carried on uncompressed (gateway.tiles = decode): its
// pixels as RGBA8 or F32 with no entropy stage, so the display nodes spend
// nothing on decoding. Flagged tiles (BACKGROUND, UNCHANGED) stay as they are.

#include <optional>

#include "protocol/error.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

// Replaces `tile`'s codec and data; the error of the decode when it fails (the tile is then unchanged).
std::optional<ProtocolError> make_raw(Tile& tile, DepthConvention convention);

}  // namespace hrr::protocol::codec
