#pragma once
// One message for a display node, built once and shared by every node it goes
// to (the fan-out's queues hold pointers to it). A tile's pixels stay in the
// tile the link delivered: its message is the tile's own bytes, its head
// written into the room before its data (protocol/tile_bytes.hpp), so the
// gateway never copies them. Where that cannot be (a tile with no data, or one
// sent again under a later frame's number) the message is encoded apart.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "protocol/messages.hpp"

namespace hrr::gateway {

struct ClusterSend {
    std::vector<std::uint8_t> encoded;           // the message, where it is not a tile's own bytes
    std::shared_ptr<const protocol::Tile> tile;  // tiles only: which tile, kept while its bytes may be sent
    std::span<const std::uint8_t> in_place;      // a tile's message in the tile's own bytes; else empty
    bool is_mark = false;                        // a frame-completion mark (counted as a frame sent)

    std::span<const std::uint8_t> bytes() const { return in_place.empty() ? std::span<const std::uint8_t>(encoded) : in_place; }
    std::size_t size() const { return bytes().size(); }
};

using Outgoing = std::shared_ptr<const ClusterSend>;

}  // namespace hrr::gateway
