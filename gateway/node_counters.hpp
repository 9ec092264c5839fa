#pragma once
// What the fan-out counts for each display node, and what the node said last
// about itself: the figures of /status's `nodes` (CONFIG.md §5).

#include <cstdint>
#include <optional>

#include "protocol/cluster_messages.hpp"

namespace hrr::gateway {

struct NodeCounters {
    int rank = 0;
    std::uint64_t tiles_sent = 0;      // TILE messages handed to its queue (flag-only ones included)
    std::uint64_t tiles_resent = 0;    // of those, UNCHANGED tiles it did not hold, sent as their last content
    std::uint64_t tiles_left_out = 0;  // TILE messages of its frames routed only to other nodes, or to none
    std::uint64_t bytes_sent = 0;      // bytes handed to MPI
    std::uint64_t frames_sent = 0;     // frame marks handed to MPI
    std::uint64_t frames_dropped = 0;  // whole frames not sent to it for its own full queue
    std::uint64_t frames_withheld = 0;  // whole frames not sent to it for another node's full queue (every node gets the same frames)
    std::uint64_t queue_frames = 0;    // now in its queue, the one going out included (at most gateway.node_queue_frames + 1)
    std::uint64_t queue_bytes = 0;     // their messages' bytes not yet handed to MPI
    std::optional<protocol::cluster::NodeStats> reported;  // what the node said last (about once a second)
};

}  // namespace hrr::gateway
