#pragma once
// Back-pressure from the link (PROTOCOL.md §3: "a server that drops a frame it
// rendered … renders it again once the link has room"). The render thread
// starts a frame only while at most about one frame waits in the session's
// send queue; a frame that finds more than about two waiting when it is ready
// is dropped whole, before its FRAME_BEGIN. "A frame" is the size of the last
// one sent, never below a floor. No I/O, no clock: fed sizes, it decides.

#include <algorithm>
#include <cstddef>

namespace hrr::remote {

class SendPacing {
public:
    explicit SendPacing(std::size_t floor_bytes = std::size_t{1} << 20) : floor_(floor_bytes), frame_(floor_bytes) {}

    void frame_sent(std::size_t bytes) { frame_ = std::max(floor_, bytes); }
    bool room_to_render(std::size_t queued_bytes) const { return queued_bytes <= frame_; }
    bool must_drop(std::size_t queued_bytes) const { return queued_bytes > 2 * frame_; }
    std::size_t frame_estimate() const { return frame_; }

private:
    std::size_t floor_;
    std::size_t frame_;
};

}  // namespace hrr::remote
