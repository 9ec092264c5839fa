#pragma once
// The gateway on one io_context thread (DESIGN.md), of parts that each do one job: the RemoteLink to the
// remote; the FramePath (assembler → router → sink, forward or decode); the RequestLoop, ticked at
// display.rate_hz (the newest head pose to every node, and a VIEW_REQUEST when one is due); codecs.auto
// (AutoCodecs) watching the frames. This class wires them, applies the running settings, and publishes
// GatewayStats for other threads. On every (re)connect it sends the codec settings, the variants to hide
// and the timestep before the first request. No MPI here: the sink is an interface.

#include <boost/asio/io_context.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <deque>
#include <memory>
#include <mutex>

#include "common/concurrency/callback_guard.hpp"
#include "common/config/cluster_config.hpp"
#include "common/time/clock.hpp"
#include "gateway/auto_codecs.hpp"
#include "gateway/codec_settings.hpp"
#include "gateway/frame_path.hpp"
#include "gateway/frame_sink.hpp"
#include "gateway/gateway_stats.hpp"
#include "gateway/motion_to_photon.hpp"
#include "gateway/rate_meter.hpp"
#include "gateway/remote_link.hpp"
#include "gateway/remote_parameters.hpp"
#include "gateway/request_loop.hpp"
#include "gateway/running_settings.hpp"
#include "gateway/scene_lights.hpp"
#include "gateway/wand_menu.hpp"

namespace hrr::gateway {

class GatewayCore {
public:
    using Clock = SteadyClock;
    // `config` is the gateway's, fixed from start (it must outlive this); its run-time settings are where
    // the running ones begin. `timers`: the clock and timers of the tick, the requests, the frames and the
    // link (a test's own, or the steady clock's; it must outlive this).
    // `motion`: where the ticks that carried new motion are told (CONFIG.md §5 motion_to_photon_ms), when
    // something measures it (the MPI fan-out, which hears the nodes' swaps); it must outlive this.
    GatewayCore(boost::asio::io_context& io, const config::ClusterConfig& config, FrameSink& sink,
                protocol::TimerService& timers = protocol::TimerService::steady(), MotionToPhoton* motion = nullptr);
    ~GatewayCore();
    void start();
    void stop();
    // A tracking datagram (tracking.source dtrack or json), on the io thread.
    void on_tracking_datagram(std::string_view datagram, std::string_view source);
    // The run-time settings (running_settings.hpp) from now on. The link stays up: new codec settings and
    // variants go out at once, the next request asks with them, and a change of gateway.tiles takes effect
    // at the next frame. On the io thread. Returns what changed, for the log ("nothing" when nothing did).
    std::string apply_settings(const RunningSettings& next);
    std::string apply_settings(const config::ClusterConfig& reloaded) { return apply_settings(running_settings_of(reloaded)); }
    // For POST /settings, before anything applies: what is wrong with the remote parameters `next` sets
    // or changes (a name the server did not announce, a value it would refuse). On the io thread.
    std::vector<std::string> settings_problems(const RunningSettings& next) const;
    // POST /actions (CONFIG.md §5): "refresh", "play", "pause", "next", "previous", "reset_navigation". An empty
    // answer: done (or queued); otherwise why not. On the io thread.
    std::string act(std::string_view action);
    // Where the settings the wand's menu changes go (SettingsControl::post, as a POST's merge patch), so that
    // GET /settings and the next POST know of them; the errors, empty when applied. Unset (as in tests
    // without a SettingsControl), the menu applies them here. On the io thread.
    using SettingsPost = std::function<std::vector<std::string>(const nlohmann::json& patch)>;
    void post_settings_with(SettingsPost post) { post_settings_ = std::move(post); }
    // Safe from any thread: what the io thread last published (each tick and frame).
    GatewayStats stats() const;
    // remote.role listen: the port it listens on (the system's choice for port 0); set by start().
    std::optional<std::uint16_t> link_listening_port() const { return link_ ? link_->listening_port() : std::nullopt; }

    void tick();

private:
    void on_link_up();
    void on_message(protocol::Message&& message);
    void on_frame_end(const protocol::FrameEnd& end);
    void on_link_down();
    void arm_tick();
    void publish_stats();
    // planned_ from the settings, and codecs.auto's choice over them.
    void plan();
    void send_codec_settings();
    // The wand's menu at this tick: what it offers, and what its trigger asked for.
    void menu_tick(protocol::cluster::PoseTick& pose);
    MenuSources menu_sources() const;
    void perform_menu_action(const std::string& action);
    // A setting the menu changes: `patch` as a POST would send it, `next` the settings it makes. Whether it took.
    bool change_from_menu(const nlohmann::json& patch, const RunningSettings& next);

    boost::asio::io_context& io_;
    const config::ClusterConfig& config_;
    protocol::TimerService& timers_;
    NowFunction now_;
    FrameSink& sink_;
    MotionToPhoton* motion_;
    Clock::time_point started_;
    RunningSettings settings_;
    config::ClusterConfig planned_;  // config_ with the settings as they run: what views are planned and routed from
    AutoCodecs auto_codecs_;
    RequestLoop requests_;
    RemoteParameters parameters_;
    SceneLights lights_;
    WandMenu menu_;
    SettingsPost post_settings_;
    std::size_t menu_page_ = 0;
    std::vector<protocol::VariantInfo> variants_;  // the remote's, as announced on this link (at most max_variants)
    static constexpr std::size_t max_variants = 64;
    // The open frame as the link carried it, for views.refresh's estimate and its coded/raw ratio.
    struct FrameOnLink {
        Clock::time_point begun;
        std::uint64_t bytes_in = 0, coded = 0, raw = 0;
    } frame_on_link_;
    FramePath frames_;
    std::unique_ptr<protocol::LinkTimer> tick_timer_;
    std::unique_ptr<RemoteLink> link_;

    mutable std::mutex stats_mutex_;  // guards the copy below, for other threads
    GatewayStats stats_;
    std::deque<double> latencies_;  // the last 1000, ms
    RateMeter bytes_in_, frames_complete_;
    CallbackGuard guard_;
};

}  // namespace hrr::gateway
