#pragma once
// remote.requests_in_flight "auto" (CONFIG.md §3): as many requests in flight as keep the remote and the
// link busy, sent no faster than they can be served. One request's round is the link's round trip plus the
// server's work plus the frame's transfer; the pipeline delivers one frame per its slowest stage (the
// server's work or the transfer). Their quotient, rounded up, is the bandwidth-delay product in frames:
// fewer leave the remote idle while requests and frames cross the link. And requests go out a little over
// one slowest stage apart, so that each finds the remote done with the last one instead of waiting behind
// it (or, with a server that spoils, being rendered for nothing): the frames come as often as the pipeline
// allows and no later than with one request at a time.
//
// The round trip is the least measured since the link came up: a PONG that queued behind frames says how
// full the link's buffers are, not how far the remote is, and counting it would fill them further. The
// stages are the medians of the last complete frames, so one slow frame does not swing them. No I/O, no
// clock: the caller passes what it measured.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <deque>
#include <optional>

namespace hrr::gateway {

class InFlightTarget {
public:
    static constexpr int most = 16;     // CONFIG.md's bound
    static constexpr int at_start = 2;  // until a frame was measured
    static constexpr std::size_t window = 16;
    static constexpr double spacing_margin = 1.1;  // requests this much over the slowest stage apart

    // One complete frame, in seconds: FRAME_END's render + composite and encode times, and the time from its
    // FRAME_BEGIN to its FRAME_END on the link. A server encodes one frame while it renders the next and
    // streams tiles as they are coded (the reference server does), so the encoding is inside the time on the
    // link, and the server's stage is the slower of rendering and encoding, not their sum. Negative or
    // non-finite figures are ignored.
    void frame(double render_s, double encode_s, double transfer_s);
    // A heartbeat's round trip, in seconds (the least one counts); unusable figures are ignored.
    void round_trip(double rtt_s);
    // The requests to keep in flight: at_start until a frame was measured; with no round trip known yet
    // it counts as nothing, so the target can only grow once it is known.
    int target() const;
    // The least time between two requests: none until a frame was measured.
    std::chrono::nanoseconds spacing() const;
    // A new link: another route, perhaps another server.
    void reset() {
        frames_.clear();
        rtt_s_.reset();
    }

private:
    struct Stages {
        double render_s, encode_s, transfer_s;
        double slowest() const;
        double round_without_rtt() const { return render_s + std::max(encode_s, transfer_s); }
    };
    Stages medians() const;
    std::deque<Stages> frames_;
    std::optional<double> rtt_s_;
};

}  // namespace hrr::gateway
