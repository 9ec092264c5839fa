#pragma once
// The head pose the gateway plans views from and ticks the nodes with
// (CONFIG.md §3–§4): computed for `static` and `scripted`, taken from DTrack
// or JSON datagrams otherwise. A datagram that does not parse or whose pose
// fails the checks is dropped and counted, and the last good pose stays; a
// pose older than tracking.timeout_ms is kept but flagged stale. Time comes
// from the caller, so tests of timeouts take no time.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/config/cluster_config.hpp"
#include "views/head_pose.hpp"

namespace hrr::gateway::tracking {

struct TrackingCounters {
    std::uint64_t datagrams = 0;
    std::uint64_t dropped = 0;        // did not parse, or a pose failed the checks
    std::uint64_t stale = 0;          // times the pose went stale
};

// `scripted`: where the head is `seconds` into the script (orbit: a horizontal circle
// around tracking.head; sway: side to side along x), facing as tracking.head_yaw_deg says.
views::HeadPose scripted_head(const config::TrackingConfig& tracking, double seconds);

class PoseTracker {
public:
    using Clock = std::chrono::steady_clock;
    PoseTracker(const config::TrackingConfig& tracking, Clock::time_point start);

    // A datagram from the tracking port; true when it gave a new head pose. `why` says why not.
    bool on_datagram(std::string_view datagram, Clock::time_point now, std::string* why = nullptr);
    views::HeadPose head(Clock::time_point now);
    bool stale(Clock::time_point now) const;
    const TrackingCounters& counters() const { return counters_; }

private:
    config::TrackingConfig config_;
    Clock::time_point start_;
    views::HeadPose last_good_;
    Clock::time_point last_good_at_;
    bool was_stale_ = false;
    TrackingCounters counters_;
};

}  // namespace hrr::gateway::tracking
