#pragma once
// FRAME_BEGIN … TILEs … FRAME_END from the link → frames numbered by the
// gateway (CONFIG.md §5 "frame numbers": 1 for the first complete frame, +1
// for each one after, never reset by a reconnect). Tiles stream through as
// they arrive (the fan-out forwards them at once, for latency), so a frame
// carries its number from its begin: the number of complete frames so far,
// plus one. A frame the link cut off is known, discarded and counted, never
// completed, and leaves no gap: the next frame takes its number, and a node
// knows that number's frame starts again when its views come again. The conversation's own rules (ids, counts, tiles in their views)
// are SessionState's; this needs only their order. No I/O.

#include <cstdint>
#include <optional>

#include "protocol/messages.hpp"

namespace hrr::gateway {

struct FrameCounters {
    std::uint64_t received = 0;  // FRAME_BEGINs
    std::uint64_t complete = 0;
    std::uint64_t cut_off = 0;   // begun, never ended: the link went down
    std::uint64_t tiles = 0;     // TILE messages, flag-only included
    std::uint64_t tiles_flagged = 0;
};

struct CompletedFrame {
    std::uint64_t number = 0;  // the gateway's
    protocol::FrameEnd end;
    std::uint64_t request_id = 0;
    std::uint32_t tiles = 0;
};

class FrameAssembler {
public:
    // The number the frame gets (complete frames + 1); a frame still open (a bug upstream) is counted as cut off.
    std::uint64_t begin(const protocol::FrameBegin& begin);
    // The number of the open frame the tile belongs to; nullopt outside a frame.
    std::optional<std::uint64_t> tile(const protocol::Tile& tile);
    std::optional<CompletedFrame> end(const protocol::FrameEnd& end);
    // The link is down: an open frame will never end. Its number, when there was one.
    std::optional<std::uint64_t> link_lost();

    std::optional<std::uint64_t> open_frame() const { return open_ ? std::optional(open_->number) : std::nullopt; }
    std::uint64_t last_number() const { return next_number_ - 1; }  // of the last complete frame; 0 before one
    const FrameCounters& counters() const { return counters_; }

private:
    struct Open {
        std::uint64_t number;
        std::uint64_t remote_id;
        std::uint64_t request_id;
        std::uint32_t tiles = 0;
    };
    std::optional<Open> open_;
    std::uint64_t next_number_ = 1;
    FrameCounters counters_;
};

}  // namespace hrr::gateway
