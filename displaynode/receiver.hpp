#pragma once
// A display node's end of the cluster (DESIGN.md: Receiver): the next
// message from the gateway, control first (pose ticks, stop), then frames;
// but the frames that came before Stop are let through before it.
// Waits without spinning a core (mpi::IdleBackoff) and trusts no size: a
// message over protocol::cluster::max_cluster_message is received into a
// byte and refused before anything of its size is allocated. A tile's data
// comes as a message of its own after its head, tagged with the tile's number
// (mpi::tile_data_tag), and is received straight into the tile
// (protocol/cluster_messages.hpp).

#include <chrono>
#include <optional>
#include <variant>

#include "common/mpi/cluster_comms.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::displaynode {

struct NoMessage {};  // the wait passed with nothing from the gateway
using Received = std::variant<NoMessage, protocol::cluster::ClusterMessage, protocol::ProtocolError>;

class Receiver {
public:
    explicit Receiver(const mpi::ClusterComms& comms) : comms_(comms) {}
    // Called on the node's MPI thread only.
    Received receive(std::chrono::milliseconds wait);

private:
    Received take(MPI_Comm comm, MPI_Message message, const MPI_Status& status);
    Received take_tile_data(MPI_Comm comm, int tag);
    void drain_orphans(MPI_Comm comm, int tag);
    std::optional<Received> frame_before_stop();
    const mpi::ClusterComms& comms_;
    std::vector<std::uint8_t> buffer_;
    std::uint64_t polls_ = 0;
    std::uint64_t tiles_ = 0;   // tile heads taken: the next one's data tag
    std::vector<int> orphans_;  // data tags whose data is to be discarded when it comes
    bool stop_seen_ = false;    // Stop came: the frames already here go first
    // A node's queue and its sends in flight hold a few frames of a few hundred messages each.
    static constexpr int max_frames_before_stop = 4096;
    int frames_before_stop_left_ = 0;
};

}  // namespace hrr::displaynode
