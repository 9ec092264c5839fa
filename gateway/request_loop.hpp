#pragma once
// The gateway's tick (DESIGN.md): at display.rate_hz the newest head pose and the wand's navigation N
// (CONFIG.md §4a) become a pose tick for every node, the timesteps play, and RequestPolicy decides
// whether a VIEW_REQUEST planned for that pose and N goes to the remote: the eye moving relative to the
// scene is what counts, whether the head moved or the scene was flown. No I/O and no clock of its own: the caller passes the time and sends what comes out, so
// every timeout here is tested without waiting.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "common/time/clock.hpp"
#include "gateway/frame_sink.hpp"
#include "gateway/in_flight_target.hpp"
#include "gateway/refresh_policy.hpp"
#include "gateway/request_policy.hpp"
#include "gateway/tracking/pose_tracker.hpp"
#include "gateway/wand_outputs.hpp"
#include "protocol/cluster_messages.hpp"
#include "views/head_pose.hpp"
#include "views/navigation.hpp"

namespace hrr::gateway {

// How a request was planned: its frame is routed by the layout it was planned with.
struct RequestShape {
    std::uint64_t id = 0;
    config::Layout layout = config::Layout::screens;
    double scale = 1;
};

class RequestLoop {
public:
    using Clock = SteadyClock;
    // `planned`: the config the views are planned from (the running settings, and codecs.auto's scale).
    RequestLoop(const config::ClusterConfig& planned, Clock::time_point start);

    // The views are planned from `planned` from now on, and the next request asks with it though the head
    // stood still. A changed scene.timestep or play_fps starts the timesteps there.
    void replan(const config::ClusterConfig& planned);
    bool on_tracking_datagram(std::string_view datagram, std::string_view source, Clock::time_point now, std::string* why);
    // N back to the identity (POST /actions reset_navigation); a new scene.to_room in replan() does it too.
    void reset_navigation();
    // A new link may reach another server over another route: "auto" starts its measurements over.
    void link_up();
    // Something the remote renders changed (a parameter): the next tick asks again though nothing moved.
    void ask_again() { ++changes_; }
    // The tick's cut went to the remote (its clip_plane was announced and takes it).
    void cut_taken(const Plane& scene_plane) { wand_outputs_.cut_taken(scene_plane); }
    // N · scene.to_room: the model the views are planned with now.
    math::Mat4 model() const { return math::multiply(navigation_.transform(), planned_.scene.to_room); }
    // ANIMATION_INFO: how many timesteps the remote has, and which it shows when asked for −1.
    void animation_info(std::uint32_t timestep_count, std::int32_t current = -1);
    // POST /actions (CONFIG.md §5): play steps at scene.play_fps (2 when it is 0); next after the last
    // timestep goes to the first, previous the reverse. Each asks for its timestep at the next tick.
    void play();
    void pause();
    void step_timesteps(int by);
    bool playing() const { return playing_; }

    struct Tick {
        protocol::cluster::PoseTick pose;
        std::optional<protocol::ViewRequest> request;  // due, and the nodes can take its frame
        std::optional<protocol::Pointer> pointer;      // the wand moved (link up only)
        std::optional<Plane> cut;                      // `cut` held and the plane moved: the remote's clip_plane, in scene coordinates
        // views.refresh: the running codecs are to come back before anything else goes out (the scene
        // changed after a refresh), or the refresh chain is to go out before this tick's request.
        bool codecs_back = false;
        std::optional<protocol::CodecSettings> codecs_first;
        // When the tick's head, N or tracked wand differs from the tick before: the arrivals of the datagrams
        // since then that moved the head or the wand (where motion_to_photon_ms begins).
        std::vector<Clock::time_point> moved_by;
    };
    Tick tick(Clock::time_point now, bool link_up, const FrameSink::Intake& intake);

    // A frame answering `request_id` is complete: the time since it was asked for, when it was outstanding.
    std::optional<std::chrono::nanoseconds> frame_complete(std::uint64_t request_id, Clock::time_point now) {
        return policy_.frame_complete(request_id, now);
    }
    // What a complete frame took (FRAME_END's render + composite and encode times, its time on the link) and the link's round trip:
    // with remote.requests_in_flight "auto", the bound on requests in flight and their pace follow (InFlightTarget).
    void frame_measured(double render_s, double encode_s, double transfer_s, std::optional<double> rtt_s);
    RequestShape shape_of(std::uint64_t request_id) const;
    RefreshPolicy& refresh() { return refresh_; }
    const RefreshPolicy& refresh() const { return refresh_; }
    const views::HeadPose& head() const { return head_; }
    const views::Navigation& navigation() const { return navigation_; }
    const views::WandState& wand() const { return wand_; }
    std::int32_t timestep() const { return timestep_ >= 0 ? timestep_ : remote_current_; }  // the one shown
    std::uint32_t timestep_count() const { return timestep_count_; }

    struct Counters {
        std::uint64_t ticks = 0, requested = 0, spoiled = 0, timed_out = 0;
        std::uint64_t held_back = 0;  // ticks at which a request was due and held: the nodes could not take a frame
        std::size_t in_flight = 0;    // requests unsettled now
        int in_flight_limit = 0;      // remote.requests_in_flight, or what "auto" makes of it now
        tracking::TrackingCounters tracking;
    };
    Counters counters() const;

private:
    void step_timestep(Clock::time_point now);
    void refresh_views(Clock::time_point now, const math::Mat4& n, const views::HeadPose& seen_by_scene, Tick& out);
    // Numbers a planned request, stamps it and remembers how it was planned (its frame is routed by that).
    void issue(protocol::ViewRequest& request, const views::HeadPose& seen_by_scene, Clock::time_point now, std::uint64_t client_time_ns,
               double scale);

    config::ClusterConfig planned_;
    tracking::PoseTracker tracker_;
    RequestPolicy policy_;
    views::HeadPose head_;
    views::Navigation navigation_;
    WandOutputs wand_outputs_;
    RefreshPolicy refresh_;
    InFlightTarget in_flight_target_;
    views::WandState wand_;
    std::optional<Clock::time_point> last_tick_at_;
    std::uint64_t changes_ = 0;         // bumped by whatever must be asked for again: settings, timestep
    std::uint32_t timestep_count_ = 1;  // from ANIMATION_INFO
    std::int32_t timestep_ = -1;        // what requests ask for
    std::int32_t remote_current_ = 0;   // the remote's current timestep, for −1 (ANIMATION_INFO)
    bool playing_ = false;              // scene.play_fps > 0, or the play action
    std::int32_t play_from_ = 0;        // the timestep playing started at
    std::optional<Clock::time_point> play_started_;  // set at the first tick that plays
    std::uint64_t tick_id_ = 0;
    std::uint64_t frames_refused_ = 0;  // by the sink, as last seen
    std::uint64_t ticks_held_ = 0;
    std::deque<RequestShape> request_shapes_;  // the last requests'
    std::vector<Clock::time_point> arrivals_;  // of the datagrams used since the last tick (at most max_arrivals)
    static constexpr std::size_t max_arrivals = 64;
    math::Mat4 last_head_ = math::identity(), last_model_ = math::identity();
    std::optional<math::Mat4> last_wand_;
};

}  // namespace hrr::gateway
