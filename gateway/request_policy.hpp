#pragma once
// When the gateway sends a VIEW_REQUEST (PROTOCOL.md §3, CONFIG.md §3): at
// most `requests_in_flight` unsettled; a frame settles its request and every
// earlier one; a newest request unsettled past `timeout` is sent again under
// a new id; and nothing is asked when neither the pose (beyond min_move /
// min_turn) nor the settings, timestep or layout changed since the last
// request, so a static scene costs the remote nothing; but a frame that
// reached no display node is asked for again though nothing changed. No I/O,
// no clock of its own: the caller passes the time.

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>

#include "views/head_pose.hpp"

namespace hrr::gateway {

class RequestPolicy {
public:
    using Clock = std::chrono::steady_clock;

    struct Limits {
        int requests_in_flight = 2;
        std::chrono::milliseconds timeout{5000};
        double min_move_m = 0.001;
        double min_turn_deg = 0.1;
    };
    explicit RequestPolicy(Limits limits) : limits_(limits) {}

    // `what_changes`: a number the caller bumps whenever settings, timestep or layout change.
    bool should_request(const views::HeadPose& pose, std::uint64_t what_changes, Clock::time_point now) const;
    // Whether there is something new to ask for (a pose beyond the limits, a change), whatever is in flight.
    bool has_news(const views::HeadPose& pose, std::uint64_t what_changes) const;
    // Records a request just sent and returns its id (strictly increasing, never reused).
    std::uint64_t sent(const views::HeadPose& pose, std::uint64_t what_changes, Clock::time_point now);
    // A frame answering `request_id` arrived complete: the time since that request was sent,
    // or nullopt when it was not outstanding (already settled by a later frame, or unknown).
    std::optional<std::chrono::nanoseconds> frame_complete(std::uint64_t request_id, Clock::time_point now);
    // The link went down: nothing is outstanding, and the first request after it goes out whatever changed.
    void link_reset();
    // A frame reached no display node (a node's queue was full): the next request goes out whatever changed,
    // so that what that frame would have shown is asked for again.
    void request_again() { must_request_ = true; }
    // remote.requests_in_flight "auto": the bound from now on (those beyond it settle as frames come), and
    // the time between two requests, kept as a schedule, so that requests sent at ticks keep that spacing
    // on average rather than rounding each gap up to the next tick (one gap may be shorter than it).
    void limit_in_flight(int requests) { limits_.requests_in_flight = requests < 1 ? 1 : requests; }
    void pace(std::chrono::nanoseconds spacing) { spacing_ = spacing; }
    int in_flight_limit() const { return limits_.requests_in_flight; }

    std::size_t in_flight() const { return outstanding_.size(); }
    std::uint64_t requested() const { return next_id_ - 1; }
    std::uint64_t spoiled() const { return spoiled_; }
    std::uint64_t timed_out() const { return timed_out_; }

private:
    struct Outstanding {
        std::uint64_t id;
        Clock::time_point sent;
    };
    bool pose_changed(const views::HeadPose& pose) const;
    bool newest_timed_out(Clock::time_point now) const;

    Limits limits_;
    std::chrono::nanoseconds spacing_{0};
    std::optional<Clock::time_point> next_allowed_;  // by the spacing
    std::deque<Outstanding> outstanding_;
    std::optional<views::HeadPose> last_pose_;
    std::uint64_t last_changes_ = 0;
    bool must_request_ = true;
    std::uint64_t next_id_ = 1;
    std::uint64_t spoiled_ = 0;
    std::uint64_t timed_out_ = 0;
};

}  // namespace hrr::gateway
