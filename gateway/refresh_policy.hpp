#pragma once
// CONFIG.md §3 `views.refresh`, decided with no clock of its own: once the scene has been still for
// after_ms (nothing for a request to ask), the current views once more at scale 1 with the lossless
// chain and without UNCHANGED tiles — unless the estimate (the views' raw bytes times the coded/raw ratio
// the chain last achieved, 1 before, over the link rate measured FRAME_BEGIN → FRAME_END on recent
// frames) exceeds max_s: then it is skipped, once per still period, and counted. The first change ends
// it: the running codecs come back. Beyond TurboVNC's ALR: triggered by the scene being still, not by the
// link being idle, and depth refreshed too, since reprojection amplifies depth error.

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>

#include "common/config/cluster_config.hpp"
#include "common/time/clock.hpp"
#include "protocol/messages.hpp"

namespace hrr::gateway {

enum class RefreshState { idle, requested, shown };
const char* to_string(RefreshState state);

struct RefreshFigures {
    std::uint64_t count = 0;     // refresh requests sent
    std::uint64_t skipped = 0;   // still periods skipped for max_s
    bool awaiting = false;       // a refresh is requested and its frame not yet complete
    bool in_force = false;       // the scene is still since the last refresh was requested
    std::uint64_t frame = 0;     // the gateway's number of the last refresh frame (0: none yet)
    double estimate_s = 0;       // the last estimate made
};

class RefreshPolicy {
public:
    using Clock = SteadyClock;
    RefreshPolicy(std::optional<config::RefreshConfig> refresh, Clock::time_point start);
    void configure(std::optional<config::RefreshConfig> refresh) { config_ = refresh; }

    // There was something to ask at this tick (the eyes moved relative to the scene, or a change): a new
    // still period begins. True when the refresh chain is in force and the running codecs must come back.
    bool changed(Clock::time_point now);
    enum class Due { no, refresh, skip };
    // At a tick with nothing to ask and nothing in flight: whether the views (of `raw_bytes` as raw pixels)
    // are to be refreshed now. `skip` counts the period as skipped.
    Due due(Clock::time_point now, std::uint64_t raw_bytes);
    void sent(std::uint64_t request_id);
    // POST /actions refresh, the menu's "refresh now": due at the next still tick, after_ms or not, once more
    // in this still period (max_s still judged).
    void request_now() { forced_ = true; }
    bool chain_in_force() const { return chain_in_force_; }
    bool is_refresh(std::uint64_t request_id) const { return request_id != 0 && request_id == request_; }
    // A frame complete: its link time and bytes (FRAME_BEGIN → FRAME_END), and for a refresh frame what
    // its chain made of its pixels.
    void frame_measured(std::uint64_t link_bytes, double link_seconds);
    void refresh_frame(std::uint64_t request_id, std::uint64_t frame_number, std::uint64_t coded, std::uint64_t raw);
    // The running settings with the refresh chain in place, UNCHANGED not allowed.
    protocol::CodecSettings codecs(protocol::CodecSettings running) const;

    bool on() const { return config_.has_value(); }
    const RefreshFigures& figures() const { return figures_; }

private:
    std::optional<config::RefreshConfig> config_;
    Clock::time_point still_since_;
    bool period_done_ = false;   // refreshed or skipped since the last change
    bool chain_in_force_ = false;
    bool forced_ = false;
    std::uint64_t request_ = 0;  // the last refresh request's id
    std::optional<double> ratio_;  // coded/raw of the refresh chain's last frame
    struct Measured {
        std::uint64_t bytes;
        double seconds;
    };
    std::deque<Measured> recent_;  // the last few frames' link bytes and times
    RefreshFigures figures_;
};

}  // namespace hrr::gateway
