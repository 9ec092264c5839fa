#include "displaynode/receive/mpi_node_link.hpp"

namespace hrr::displaynode {

void MpiNodeLink::report(const protocol::cluster::NodeStats& stats) { send_control(stats); }

void MpiNodeLink::swapped(const protocol::cluster::Swapped& swap) { send_control(swap); }

void MpiNodeLink::send_control(const protocol::cluster::ClusterMessage& message) {
    const auto bytes = protocol::cluster::encode(message);
    MPI_Send(bytes.data(), int(bytes.size()), MPI_BYTE, mpi::gateway_rank, mpi::message_tag, comms_.control());  // small: MPI buffers it
}

}  // namespace hrr::displaynode
