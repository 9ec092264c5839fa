#pragma once
// The head pose the gateway plans views from and ticks the nodes with
// (CONFIG.md §3–§4), and the wand it navigates with (§4a): computed for
// `static` and `scripted` (the wand from interaction.script), taken from DTrack
// (`6d`, `6df2`) or JSON datagrams otherwise. A datagram that does not parse,
// comes from a source not allowed, or whose pose fails the checks is dropped
// and counted, and nothing of it is used: the last good poses stay. A head
// pose older than tracking.timeout_ms is kept but flagged stale; a wand heard
// of no longer than that is untracked with its buttons released, so a lost
// tracker never flies on. Time comes from the caller, so tests of timeouts
// take no time.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/config/cluster_config.hpp"
#include "views/head_pose.hpp"
#include "views/navigation.hpp"
#include "views/pose_prediction.hpp"

namespace hrr::gateway::tracking {

struct TrackingCounters {
    std::uint64_t datagrams = 0;
    std::uint64_t dropped = 0;        // did not parse, a pose failed the checks, or from a source not allowed
    std::uint64_t stale = 0;          // times the pose went stale
    std::uint64_t foreign = 0;        // of the dropped: from a source not in tracking.allowed_sources
};

// `scripted`: where the head is `seconds` into the script (orbit: a horizontal circle
// around tracking.head; sway: side to side along x), facing as tracking.head_yaw_deg says.
views::HeadPose scripted_head(const config::TrackingConfig& tracking, double seconds);
// interaction.script `seconds` in: the step it is in (repeating, or the last one held).
views::WandState scripted_wand(const config::InteractionConfig& interaction, double seconds);

class PoseTracker {
public:
    using Clock = std::chrono::steady_clock;
    PoseTracker(const config::TrackingConfig& tracking, const config::InteractionConfig& interaction, Clock::time_point start);

    // A datagram from the tracking port, from IP address `source`; true when it gave a new head
    // pose or wand. `why` says why not.
    bool on_datagram(std::string_view datagram, std::string_view source, Clock::time_point now, std::string* why = nullptr);
    views::HeadPose head(Clock::time_point now);
    views::WandState wand(Clock::time_point now) const;
    bool stale(Clock::time_point now) const;
    const TrackingCounters& counters() const { return counters_; }
    // Whether the last datagram used moved something: it changed the head pose or the wand (its pose, buttons
    // or joystick), or its joystick is deflected (it flies N on, CONFIG.md §4a).
    bool last_datagram_moved() const { return last_moved_; }

private:
    bool datagrams_in_use() const;
    bool allowed(std::string_view source) const;

    config::TrackingConfig config_;
    config::InteractionConfig interaction_;
    Clock::time_point start_;
    views::HeadPose last_good_;
    Clock::time_point last_good_at_;
    std::optional<views::WandState> last_wand_;
    Clock::time_point last_wand_at_;
    bool was_stale_ = false;
    bool last_moved_ = false;
    views::PosePredictor head_samples_, wand_samples_;  // for tracking.predict_ms
    TrackingCounters counters_;
};

}  // namespace hrr::gateway::tracking
