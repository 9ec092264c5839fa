#pragma once
// One display node's outgoing frames (gateway.node_queue_frames): the
// messages of whole frames, oldest first. When a frame begins while
// `capacity` frames still wait unsent, the oldest of those is dropped — whole,
// never a single tile, and never one already partly handed to MPI (the node
// needs all of it or none) — and with it every frame after it that holds an
// UNCHANGED tile, which the node could not decode without the frame before
// (TileContinuity). A slow node thus loses frames, not the link nor the other
// nodes. The fan-out gives a queue no new frame while it is full (every node
// gets the same frames: MpiFanout), so these drops are its last line, for a
// caller that does not. No I/O and no locks: the fan-out owns it.

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "gateway/cluster_send.hpp"

namespace hrr::gateway {

class NodeQueue {
public:
    explicit NodeQueue(std::size_t capacity_frames) : capacity_(capacity_frames) {}

    // The frames dropped to make room: when any, the node will not have the frame before this one.
    std::size_t begin_frame(std::uint64_t frame);
    void push(Outgoing message);  // to the newest frame
    void end_frame();          // the newest frame has all its messages (its mark included)
    // The newest frame will never be complete (the link cut it off): what of it waits unsent goes.
    void abandon_frame();

    // The next message for MPI, oldest frame first; nullopt when nothing can go yet.
    std::optional<Outgoing> pop();

    std::size_t frames_waiting() const { return frames_.size(); }
    std::size_t frames_unsent() const;  // of those, none of whose messages has gone to MPI
    // A frame not given to this queue: it was full (dropped, as the queue's own drops are), or another was (withheld).
    void count_refused(bool full) { ++(full ? dropped_ : withheld_); }
    std::uint64_t frames_withheld() const { return withheld_; }
    std::size_t bytes_waiting() const { return bytes_; }
    std::uint64_t frames_dropped() const { return dropped_; }

private:
    struct Frame {
        std::uint64_t number = 0;
        std::deque<Outgoing> messages;
        bool complete = false;
        bool started = false;  // a message of it has gone to MPI
    };
    std::deque<Frame>::iterator drop(std::deque<Frame>::iterator frame);  // the frame after it

    std::size_t capacity_;
    std::deque<Frame> frames_;
    std::size_t bytes_ = 0;
    std::uint64_t dropped_ = 0;
    std::uint64_t withheld_ = 0;
};

}  // namespace hrr::gateway
