#include "displaynode/receiver.hpp"

namespace hrr::displaynode {

using namespace protocol;
using Clock = std::chrono::steady_clock;

Received Receiver::take(MPI_Comm comm, MPI_Message message, const MPI_Status& status) {
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    if (count < 0 || std::size_t(count) > cluster::max_cluster_message) {
        std::uint8_t discard = 0;
        MPI_Status ignored;
        MPI_Mrecv(&discard, 1, MPI_BYTE, &message, &ignored);  // truncated on purpose: the message is gone
        return ProtocolError{ErrorCode::payload_too_large, "a cluster message of " + std::to_string(count) + " bytes"};
    }
    buffer_.resize(std::size_t(count));
    MPI_Mrecv(buffer_.data(), count, MPI_BYTE, &message, MPI_STATUS_IGNORE);
    (void)comm;
    auto decoded = cluster::decode(buffer_);
    if (!decoded) return decoded.error();
    return std::move(decoded.value());
}

Received Receiver::receive(std::chrono::milliseconds wait) {
    const auto deadline = Clock::now() + wait;
    mpi::IdleBackoff backoff;
    while (true) {
        for (MPI_Comm comm : {comms_.control(), comms_.frames()}) {
            int found = 0;
            MPI_Message message;
            MPI_Status status;
            MPI_Improbe(mpi::gateway_rank, mpi::message_tag, comm, &found, &message, &status);
            if (found) return take(comm, message, status);
        }
        if (Clock::now() >= deadline) return NoMessage{};
        backoff.idle();
    }
}

}  // namespace hrr::displaynode
