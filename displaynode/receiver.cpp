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

// Waits at most `patience`, without spinning, for `request`; cancels it when it does not complete.
// The result of MPI_Test, or MPI_ERR_PENDING when cancelled.
int finish(MPI_Request& request, MPI_Status& status, std::chrono::milliseconds patience) {
    const auto deadline = Clock::now() + patience;
    mpi::IdleBackoff backoff;
    while (true) {
        int done = 0;
        const int result = MPI_Test(&request, &done, &status);
        if (done) return result;
        if (result == MPI_SUCCESS) {
            const auto pause = backoff.next_wait();
            if (pause.count() == 0) continue;
            if (Clock::now() < deadline) {
                std::this_thread::sleep_for(pause);
                continue;
            }
        }
        MPI_Cancel(&request);
        MPI_Wait(&request, &status);
        int cancelled = 0;
        MPI_Test_cancelled(&status, &cancelled);
        return cancelled ? MPI_ERR_PENDING : MPI_SUCCESS;  // not cancelled: it completed after all
    }
}

}  // namespace

Received Receiver::take(MPI_Comm comm, MPI_Message message, const MPI_Status& status) {
    const int count = byte_count(status);
    const bool frames = comm == comms_.frames();
    if (count < 0 || std::size_t(count) > cluster::max_cluster_message) {
        std::uint8_t first = 0;  // what MPI fills of a truncated message: its kind, by which a tile head is still counted
        MPI_Mrecv(&first, 1, MPI_BYTE, &message, MPI_STATUS_IGNORE);
        if (frames && first == std::uint8_t(cluster::Kind::tile)) orphans_.push_back(mpi::tile_data_tag(tiles_++));
        return ProtocolError{ErrorCode::payload_too_large, "a cluster message of " + std::to_string(count) + " bytes"};
    }
    buffer_.resize(std::size_t(count));
    MPI_Mrecv(buffer_.data(), count, MPI_BYTE, &message, MPI_STATUS_IGNORE);
    if (cluster::kind_of(buffer_) == cluster::Kind::tile) {
        if (!frames) return ProtocolError{ErrorCode::unexpected_message, "a tile on the control communicator"};
        return take_tile_data(comm, mpi::tile_data_tag(tiles_++));
    }
    auto decoded = cluster::decode(buffer_);
    if (!decoded) return decoded.error();
    return std::move(decoded.value());
}

// buffer_ holds a tile's head; its data is the gateway's message of `tag` on `comm` (the tags number a
// node's tiles, so a head only ever meets its own data), received straight into the tile. A head that
// is refused still has its data sent: it is discarded, now or, when it comes later, before its tag is
// used again.
Received Receiver::take_tile_data(MPI_Comm comm, int tag) {
    drain_orphans(comm, tag);
    auto head = cluster::decode_tile_head(buffer_);
    if (!head) {
        orphans_.push_back(tag);
        drain_orphans(comm, tag);
        return head.error();
    }
    const std::size_t size = head.value().part.data_size;
    // One byte more than announced, so that a longer message shows as a count, not a truncation.
    std::vector<std::uint8_t> data(size + 1);
    MPI_Request request;
    MPI_Irecv(data.data(), int(data.size()), MPI_BYTE, mpi::gateway_rank, tag, comm, &request);
    MPI_Status status;
    const int result = finish(request, status, std::chrono::milliseconds(1000));
    if (result == MPI_ERR_PENDING) {
        orphans_.push_back(tag);
        return ProtocolError{ErrorCode::malformed_payload, "no tile data within 1 s of its head"};
    }
    const int count = result == MPI_SUCCESS ? byte_count(status) : -1;  // -1: longer still, truncated
    if (count < 0 || std::size_t(count) != size)
        return ProtocolError{ErrorCode::malformed_payload,
                             "tile data of " + std::to_string(count) + " bytes where its head says " + std::to_string(size)};
    data.pop_back();
    auto tile = cluster::with_data(std::move(head.value()), std::move(data));
    if (!tile) return tile.error();
    return cluster::ClusterMessage(std::move(tile.value()));
}

// Data whose head was refused, or whose receive gave up, is discarded once it is there.
void Receiver::drain_orphans(MPI_Comm comm, int tag) {
    std::erase_if(orphans_, [&](int orphan) {
        if (orphan != tag) return false;
        int found = 0;
        MPI_Message message;
        MPI_Status status;
        MPI_Improbe(mpi::gateway_rank, orphan, comm, &found, &message, &status);
        if (found) discard(message);
        return found != 0;
    });
}

// Stop comes on the control communicator, after the frames the gateway sent before it. A probe of control
// can find it in the same progress that brought the last of those frames in: they are let through first.
// MPI orders messages within a communicator only; the transports Open MPI uses between a pair of ranks
// (shared memory, one TCP link, one InfiniBand rail) deliver in the order sent, so what was sent before
// the Stop is here when the Stop is. At most the frames a node can have on their way (its queue and what
// is in flight) are let through, so a sender that went on could not hold the Stop back.
std::optional<Received> Receiver::frame_before_stop() {
    int found = 0;
    MPI_Message message;
    MPI_Status status;
    if (frames_before_stop_left_ > 0) MPI_Improbe(mpi::gateway_rank, mpi::message_tag, comms_.frames(), &found, &message, &status);
    if (found) {
        --frames_before_stop_left_;
        return take(comms_.frames(), message, status);
    }
    stop_seen_ = false;
    return std::nullopt;
}

Received Receiver::receive(std::chrono::milliseconds wait) {
    if (stop_seen_) {
        if (auto frame = frame_before_stop()) return std::move(*frame);
        return cluster::ClusterMessage(cluster::Stop{});
    }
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
            if (!found) continue;
            Received got = take(comm, message, status);
            const auto* m = std::get_if<cluster::ClusterMessage>(&got);
            if (comm != comms_.control() || !m || !std::holds_alternative<cluster::Stop>(*m)) return got;
            stop_seen_ = true;
            frames_before_stop_left_ = max_frames_before_stop;
            if (auto frame = frame_before_stop()) return std::move(*frame);
            return got;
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
