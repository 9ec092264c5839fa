#pragma once
// What the gateway's io thread publishes of itself, for /status, /metrics and the live page
// (CONFIG.md §5): these include only this header.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "gateway/frame_assembler.hpp"
#include "gateway/link_counters.hpp"
#include "gateway/motion_to_photon.hpp"
#include "gateway/refresh_policy.hpp"
#include "gateway/tracking/pose_tracker.hpp"
#include "protocol/cluster_messages.hpp"
#include "protocol/messages.hpp"
#include "views/navigation.hpp"

namespace hrr::gateway {

struct LatencyFigures {
    double last = 0, mean = 0, p50 = 0, p95 = 0, max = 0;  // ms, request sent → frame complete
};

// Every latency since start, for Prometheus: counts at or below each bound (not cumulative here).
struct LatencyHistogram {
    static constexpr std::array<double, 12> bounds_ms{5, 10, 20, 35, 50, 75, 100, 150, 250, 500, 1000, 2500};
    std::array<std::uint64_t, bounds_ms.size() + 1> counts{};  // the last one: above every bound
    std::uint64_t count = 0;
    double sum_ms = 0;
    void add(double ms);
};

// Bytes of tile data as they came over the link and as raw pixels (4 bytes each), per layer: the
// compression the codec chain achieves on tiles that carry pixels (flag-only tiles left aside).
struct TileByteCounts {
    std::uint64_t coded = 0, raw = 0;
};

// codecs.auto's running choice, for /status and the page.
struct AutoCodecFigures {
    std::string chain;
    double scale = 1, predicted_hz = 0, link_bytes_per_s = 0;
    std::string reason;
    std::uint64_t switches = 0;
};

// CONFIG.md §5 `navigation`.
struct NavigationFigures {
    config::NavigationMode mode = config::NavigationMode::fly;
    bool grabbing = false;
    math::Mat4 to_room = math::identity();  // N · scene.to_room
    views::WandState wand;
};

// views.guard_band's cost (CONFIG.md §3): the pixels a request of every screen's views asks for beyond
// the screens' own (after views.scale); 0 for cube layouts and `asis`.
struct GuardBandFigures {
    double fraction = 0;
    std::uint64_t screen_pixels = 0, extra_pixels = 0;
};

struct GatewayStats {
    LinkCounters link;
    FrameCounters frames;
    std::uint64_t requested = 0, spoiled = 0, timed_out = 0;
    std::uint64_t held_back = 0;  // ticks at which a request was due and held: a display node's queue was full
    std::size_t in_flight = 0;    // requests unsettled now
    int in_flight_limit = 0;      // remote.requests_in_flight, or what "auto" makes of it now
    std::uint64_t tiles_left_out = 0;  // flagged, or routed to no node
    std::uint64_t ticks = 0;
    LatencyFigures latency_ms;
    LatencyHistogram latency_histogram;
    TileByteCounts color_bytes, depth_bytes;
    tracking::TrackingCounters tracking;
    double bandwidth_in_bps_1s = 0, bandwidth_in_bps_10s = 0;  // bits a second on the wire
    double frames_per_s = 0;                                    // complete frames, over the last 10 s
    double uptime_s = 0;
    config::Layout layout = config::Layout::screens;  // the running one (SIGHUP may change it)
    std::optional<AutoCodecFigures> auto_codecs;      // when codecs.auto is on
    std::vector<protocol::ParameterInfo> parameters;  // the remote's, values as it last confirmed them
    NavigationFigures navigation;
    bool playing = false;
    RefreshFigures refresh;
    std::optional<MotionToPhoton::Figures> motion_to_photon;
    std::optional<protocol::cluster::MenuShown> menu;  // while the wand's menu is open
    GuardBandFigures guard_band;  // where the nodes' swaps are heard (the MPI fan-out)
};

}  // namespace hrr::gateway
