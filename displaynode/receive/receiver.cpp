#include "displaynode/receive/receiver.hpp"

#include <optional>
#include <span>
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

// Errors return (ClusterComms): a receive that failed leaves bytes unset, which must not pass for a message.
bool received_whole(std::span<std::uint8_t> into, MPI_Message& message) {
    MPI_Status status;
    return MPI_Mrecv(into.data(), int(into.size()), MPI_BYTE, &message, &status) == MPI_SUCCESS && byte_count(status) == int(into.size());
}

ProtocolError cut_short(int count) {
    return {ErrorCode::malformed_payload, "a cluster message of " + std::to_string(count) + " bytes did not arrive whole"};
}

Received as_received(Result<cluster::ClusterMessage>&& message) {
    if (!message) return message.error();
    return std::move(message.value());
}

}  // namespace

Received Receiver::take(MPI_Comm comm, MPI_Message message, const MPI_Status& status) {
    const int count = byte_count(status);
    const bool frames = comm == comms_.frames();
    if (count < 0 || std::size_t(count) > cluster::max_cluster_message) {
        discard(message);
        return ProtocolError{ErrorCode::payload_too_large, "a cluster message of " + std::to_string(count) + " bytes"};
    }
    // A tile with data is received into a tile of its own, its head into the room before the data
    // (cluster_messages.hpp); a frame's views are as long, and are decoded from there alike.
    if (auto into = frames ? cluster::receive_in_place(std::size_t(count)) : std::nullopt) {
        if (!received_whole(into->message, message)) return cut_short(count);  // its bytes were never set: not decoded
        return as_received(cluster::decode_in_place(std::move(*into)));
    }
    buffer_.resize(std::size_t(count));
    if (!received_whole(buffer_, message)) return cut_short(count);
    if (!frames && cluster::kind_of(buffer_) == cluster::Kind::tile)
        return ProtocolError{ErrorCode::unexpected_message, "a tile on the control communicator"};
    return as_received(cluster::decode(buffer_));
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
