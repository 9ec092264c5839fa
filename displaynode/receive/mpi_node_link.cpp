#include "displaynode/receive/mpi_node_link.hpp"

namespace hrr::displaynode {

void MpiNodeLink::report(const protocol::cluster::NodeStats& stats) {
    const auto bytes = protocol::cluster::encode(stats);
    MPI_Send(bytes.data(), int(bytes.size()), MPI_BYTE, mpi::gateway_rank, mpi::message_tag, comms_.control());  // small: MPI buffers it
}

}  // namespace hrr::displaynode
