#include "displaynode/receiver.hpp"

#include <optional>
#include <string>
#include <thread>

namespace hrr::displaynode {

using namespace protocol;
using Clock = std::chrono::steady_clock;

namespace {

// Received into one byte (a truncation MPI reports and we ignore): the message is gone, nothing of its size allocated.
void discard(MPI_Message& message) {
    std::uint8_t byte = 0;
    MPI_Mrecv(&byte, 1, MPI_BYTE, &message, MPI_STATUS_IGNORE);
}

int byte_count(const MPI_Status& status) {
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    return count;
}

// Receives exactly `size` bytes into `data`: the gateway's next `tag` message on `comm`, waited for at
// most `patience` without spinning; a message of another size is an error (and consumed).
std::optional<std::string> receive_exactly(MPI_Comm comm, int tag, std::size_t size, std::vector<std::uint8_t>& data,
                                           std::chrono::milliseconds patience) {
    MPI_Request request;
    // One byte more than expected, so that a longer message shows as a count, not a truncation.
    data.resize(size + 1);
    MPI_Irecv(data.data(), int(data.size()), MPI_BYTE, mpi::gateway_rank, tag, comm, &request);
    const auto deadline = Clock::now() + patience;
    mpi::IdleBackoff backoff;
    MPI_Status status;
    int result = MPI_SUCCESS;
    for (int done = 0; !done;) {
        result = MPI_Test(&request, &done, &status);
        if (done || result != MPI_SUCCESS) break;
        const auto pause = backoff.next_wait();
        if (pause.count() == 0) continue;
        if (Clock::now() >= deadline) {
            MPI_Cancel(&request);
            MPI_Wait(&request, MPI_STATUS_IGNORE);
            return "no tile data within " + std::to_string(patience.count()) + " ms of its head";
        }
        std::this_thread::sleep_for(pause);
    }
    data.pop_back();
    const int count = result == MPI_SUCCESS ? byte_count(status) : -1;  // -1: longer still, truncated
    if (count < 0 || std::size_t(count) != size)
        return "tile data of " + std::to_string(count) + " bytes where its head says " + std::to_string(size);
    return std::nullopt;
}

}  // namespace

Received Receiver::take(MPI_Comm comm, MPI_Message message, const MPI_Status& status) {
    const int count = byte_count(status);
    if (count < 0 || std::size_t(count) > cluster::max_cluster_message) {
        discard(message);
        return ProtocolError{ErrorCode::payload_too_large, "a cluster message of " + std::to_string(count) + " bytes"};
    }
    buffer_.resize(std::size_t(count));
    MPI_Mrecv(buffer_.data(), count, MPI_BYTE, &message, MPI_STATUS_IGNORE);
    if (comm == comms_.frames() && cluster::kind_of(buffer_) == cluster::Kind::tile) return take_tile_data(comm);
    auto decoded = cluster::decode(buffer_);
    if (!decoded) return decoded.error();
    return std::move(decoded.value());
}

// buffer_ holds a tile's head; its data is the gateway's next tile_data_tag message on `comm`, received
// straight into the tile. It is taken whatever the head said, so the next head meets its own data.
Received Receiver::take_tile_data(MPI_Comm comm) {
    auto head = cluster::decode_tile_head(buffer_);
    if (!head) {
        MPI_Message message;
        MPI_Status status;
        int found = 0;
        for (int polls = 0; !found && polls < 1000; ++polls) MPI_Improbe(mpi::gateway_rank, mpi::tile_data_tag, comm, &found, &message, &status);
        if (found) discard(message);
        return head.error();
    }
    std::vector<std::uint8_t> data;
    if (auto error = receive_exactly(comm, mpi::tile_data_tag, head.value().part.data_size, data, std::chrono::milliseconds(1000)))
        return ProtocolError{ErrorCode::malformed_payload, *error};
    auto tile = cluster::with_data(std::move(head.value()), std::move(data));
    if (!tile) return tile.error();
    return cluster::ClusterMessage(std::move(tile.value()));
}

Received Receiver::receive(std::chrono::milliseconds wait) {
    const auto deadline = Clock::now() + wait;
    mpi::IdleBackoff backoff;
    while (true) {
        // Control comes first, but is looked for only every few polls while frames flow: each probe
        // costs about as much as the message it finds, and a tick may wait a few tiles.
        const bool look_at_control = polls_++ % 8 == 0;
        for (MPI_Comm comm : {comms_.control(), comms_.frames()}) {
            if (comm == comms_.control() && !look_at_control) continue;
            int found = 0;
            MPI_Message message;
            MPI_Status status;
            MPI_Improbe(mpi::gateway_rank, mpi::message_tag, comm, &found, &message, &status);
            if (found) return take(comm, message, status);
        }
        if (!look_at_control) {  // nothing in frames: control next, at once
            polls_ = 0;
            continue;
        }
        const auto pause = backoff.next_wait();
        if (pause.count() == 0) continue;
        if (Clock::now() >= deadline) return NoMessage{};
        std::this_thread::sleep_for(pause);
    }
}

}  // namespace hrr::displaynode
