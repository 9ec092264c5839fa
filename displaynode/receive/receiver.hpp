#pragma once
// A display node's end of the cluster (DESIGN.md: Receiver): the next
// message from the gateway, control first (pose ticks, stop), then frames;
// but the frames that came before Stop are let through before it.
// Waits without spinning a core (mpi::IdleBackoff) and trusts no size: a
// message over protocol::cluster::max_cluster_message is received into a
// byte and refused before anything of its size is allocated. A tile is one
// message, received straight into a tile of its own, its head into the room
// before its data (protocol/cluster_messages.hpp).

#include <chrono>
#include <optional>
#include <variant>

#include "common/mpi/cluster_comms.hpp"
#include "displaynode/receive/node_link.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::displaynode {


class Receiver {
public:
    explicit Receiver(const mpi::ClusterComms& comms) : comms_(comms) {}
    // Called on the node's MPI thread only.
    Received receive(std::chrono::milliseconds wait);

private:
    Received take(MPI_Comm comm, MPI_Message message, const MPI_Status& status);
    std::optional<Received> frame_before_stop();
    const mpi::ClusterComms& comms_;
    std::vector<std::uint8_t> buffer_;
    std::uint64_t polls_ = 0;
    bool stop_seen_ = false;    // Stop came: the frames already here go first
    // A node's queue and its sends in flight hold a few frames of a few hundred messages each.
    static constexpr int max_frames_before_stop = 4096;
    int frames_before_stop_left_ = 0;
};

}  // namespace hrr::displaynode
