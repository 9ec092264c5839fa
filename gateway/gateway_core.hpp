#pragma once
// The gateway's frame and control paths on one io_context thread (DESIGN.md):
// link messages → FrameAssembler → Router → FrameSink (the MPI fan-out),
// tiles passed on as they arrive (gateway.tiles = forward) or, decoded on a
// thread pool to raw RGBA8/F32, when their frame is complete (decode),
// and a tick at display.rate_hz: the newest head pose goes to every node, and
// RequestPolicy decides whether a VIEW_REQUEST from ViewPlanner goes to the
// remote. On every (re)connect it sends the codec settings, the variants to
// hide and the timestep before the first request. No MPI here.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <array>
#include <deque>
#include <memory>
#include <mutex>

#include "common/concurrency/thread_pool.hpp"
#include "common/config/cluster_config.hpp"
#include "gateway/codec_policy.hpp"
#include "gateway/codec_settings.hpp"
#include "gateway/frame_assembler.hpp"
#include "gateway/frame_sink.hpp"
#include "gateway/rate_meter.hpp"
#include "gateway/remote_link.hpp"
#include "gateway/request_policy.hpp"
#include "gateway/router.hpp"
#include "gateway/tracking/pose_tracker.hpp"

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
struct TileBytes {
    std::uint64_t coded = 0, raw = 0;
};

// codecs.auto's running choice, for /status and the page.
struct AutoCodecFigures {
    std::string chain;
    double scale = 1, predicted_hz = 0, link_bytes_per_s = 0;
    std::string reason;
    std::uint64_t switches = 0;
};

struct GatewayStats {
    LinkCounters link;
    FrameCounters frames;
    std::uint64_t requested = 0, spoiled = 0, timed_out = 0;
    std::uint64_t held_back = 0;  // ticks at which a request was due and held: a display node's queue was full
    std::uint64_t tiles_left_out = 0;  // flagged, or routed to no node
    std::uint64_t ticks = 0;
    LatencyFigures latency_ms;
    LatencyHistogram latency_histogram;
    TileBytes color_bytes, depth_bytes;
    tracking::TrackingCounters tracking;
    double bandwidth_in_bps_1s = 0, bandwidth_in_bps_10s = 0;  // bits a second on the wire
    double frames_per_s = 0;                                    // complete frames, over the last 10 s
    double uptime_s = 0;
    config::Layout layout = config::Layout::screens;  // the running one (SIGHUP may change it)
    std::optional<AutoCodecFigures> auto_codecs;      // when codecs.auto is on
};

class GatewayCore {
public:
    using Clock = std::chrono::steady_clock;
    GatewayCore(boost::asio::io_context& io, config::ClusterConfig config, FrameSink& sink);
    ~GatewayCore();
    void start();
    void stop();
    // A tracking datagram (tracking.source dtrack or json), on the io thread.
    void on_tracking_datagram(std::string_view datagram);
    // The settings that may change while the gateway runs (CONFIG.md §1, SIGHUP): `codecs`, `views`,
    // `scene`, `display.eye_separation_m`, and `gateway.tiles`, taken from `reloaded`; the rest of the
    // running config stays. The link stays up: new codec settings and variants go out at once, the
    // next request asks with them, and a change of gateway.tiles takes effect at the next frame.
    // On the io thread. Returns what changed, for the log ("nothing" when nothing did).
    std::string apply_settings(const config::ClusterConfig& reloaded);
    // Safe from any thread: what the io thread last published (each tick and frame).
    GatewayStats stats() const;
    // remote.role listen: the port it listens on (the system's choice for port 0); set by start().
    std::optional<std::uint16_t> link_listening_port() const { return link_ ? link_->listening_port() : std::nullopt; }

private:
    void on_link_up();
    void on_message(protocol::Message&& message);
    void on_link_down();
    void tick();
    void arm_tick();
    void publish_stats();
    void step_timestep(std::chrono::steady_clock::time_point now);
    void pass_on(std::uint64_t number, protocol::Tile&& tile);
    void decode_held_tiles();
    struct RequestShape {
        std::uint64_t id;
        config::Layout layout;
        double scale;
    };
    RequestShape shape_of_request(std::uint64_t request_id) const;
    void restart_auto_policy();
    void learn_from_frame(const protocol::FrameEnd& end, const RequestShape& shape, Clock::time_point ended, std::uint64_t bytes_in_at_end);
    void apply_auto_choice(const AutoChoice& choice);

    boost::asio::io_context& io_;
    config::ClusterConfig config_;
    FrameSink& sink_;
    std::chrono::steady_clock::time_point started_;
    tracking::PoseTracker tracker_;
    RequestPolicy policy_;
    std::uint64_t frames_refused_ = 0;  // by the sink, as last seen
    std::uint64_t ticks_held_ = 0;      // a request due, and held: the nodes could not take a frame
    FrameAssembler assembler_;
    std::optional<Router> router_;
    std::optional<protocol::FrameBegin> open_begin_;  // the router points into its views
    std::uint64_t changes_ = 0;
    std::uint32_t timestep_count_ = 1;  // from ANIMATION_INFO
    std::int32_t timestep_ = -1;        // what requests ask for
    std::uint64_t tick_id_ = 0;
    std::deque<RequestShape> request_shapes_;  // the last requests': frames route by their layout
    views::HeadPose head_;
    boost::asio::steady_timer tick_timer_;
    std::unique_ptr<RemoteLink> link_;
    std::unique_ptr<ThreadPool> decode_pool_;  // gateway.tiles = decode, from the frame begun last
    config::TileHandling tiles_mode_;          // what the next frame uses
    std::vector<protocol::Tile> held_;         // the open frame's tiles, in decode mode
    std::uint64_t tiles_refused_ = 0;          // did not decode at the gateway (decode mode)
    // codecs.auto: the policy, and what the open frame has shown it so far.
    std::optional<CodecPolicy> auto_policy_;
    struct OpenFrameFigures {
        Clock::time_point begun;
        std::uint64_t bytes_in_at_begin = 0;
        FrameObservation seen;
        protocol::CodecSettings expected;  // what the policy's chain codes tiles with
        bool one_chain = true;             // every tile so far coded so
        bool valid = false;     // begun under the running policy
    } open_figures_;

    mutable std::mutex stats_mutex_;  // guards the copy below, for other threads
    GatewayStats stats_;
    std::deque<double> latencies_;  // the last 1000, ms
    RateMeter bytes_in_, frames_complete_;
    CallbackGuard guard_;
};

}  // namespace hrr::gateway
