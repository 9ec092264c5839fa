#pragma once
// One message for a display node, built once and shared by every node it goes
// to (the fan-out's queues hold pointers to it). A tile's pixels stay in the
// tile the link delivered: over MPI they follow `head` as a message of their
// own (protocol::cluster::tile_head_size), so the gateway never copies them.

#include <cstdint>
#include <memory>
#include <vector>

#include "protocol/messages.hpp"

namespace hrr::gateway {

struct ClusterSend {
    std::vector<std::uint8_t> head;              // an encoded cluster message, or a tile's head
    std::shared_ptr<const protocol::Tile> tile;  // tiles only: its data is the second message
    bool is_mark = false;                        // a frame-completion mark (counted as a frame sent)

    std::size_t size() const { return head.size() + (tile ? tile->data.size() : 0); }
};

using Outgoing = std::shared_ptr<const ClusterSend>;

}  // namespace hrr::gateway
