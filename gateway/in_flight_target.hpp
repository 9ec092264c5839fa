#pragma once
// remote.requests_in_flight "auto" (CONFIG.md §3): as many requests in flight as keep the remote and the
// link busy. One request's round is the link's round trip plus the server's work plus the frame's
// transfer; the pipeline delivers one frame per its slowest stage (the server's work or the transfer).
// Their quotient, rounded up, is the bandwidth-delay product in frames: fewer leave the remote idle
// while requests and frames cross the link, more only queue (or, with a server that spoils, are sent for
// nothing). From the medians of the last complete frames, so one slow frame does not swing it. No I/O,
// no clock: the caller passes what it measured.

#include <cstddef>
#include <deque>
#include <optional>

namespace hrr::gateway {

class InFlightTarget {
public:
    static constexpr int most = 16;      // CONFIG.md's bound
    static constexpr int at_start = 2;   // until a frame was measured
    static constexpr std::size_t window = 16;

    // One complete frame: the server's work (FRAME_END's render + composite + encode) and the time from
    // its FRAME_BEGIN to its FRAME_END on the link, in seconds. Negative or non-finite figures are ignored.
    void frame(double server_s, double transfer_s);
    // The target for a link whose round trip is `rtt_s` (nullopt while no heartbeat came back: the
    // round trip is then taken as nothing, so the target can only grow once it is known).
    int target(std::optional<double> rtt_s) const;
    void reset() { frames_.clear(); }

private:
    struct Sample {
        double server_s, transfer_s;
    };
    std::deque<Sample> frames_;
};

}  // namespace hrr::gateway
